// sortboth-render as a user runs it: outputs that match the library, and bad arguments
// that give a clear message, exit code 2 and no output file.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sortboth/image_io.hpp"
#include "support/image_expectations.hpp"
#include "support/run_command.hpp"
#include "support/temp_folder.hpp"

namespace sb::test {
namespace {

namespace fs = std::filesystem;

class RenderCli : public TempFolderTest {
 protected:
  RunResult run(const std::string& args) { return runTool(SORTBOTH_RENDER_EXE, args, folder_); }
};

constexpr const char* kScene = "--triangles 20000 --size 101x77 --view 20,10,0.9";

TEST_F(RenderCli, TileAndSlabOutputsRebuildTheFullFrame) {
  ASSERT_EQ(run(std::string(kScene) + " --out " + out("full.png") + " --depth-out " + out("full_z.exr")).exitCode, 0);
  const RunResult tile = run(std::string(kScene) + " --tile 30,20,50,40 --out " + out("tile.png"));
  ASSERT_EQ(tile.exitCode, 0) << tile.stderrText;
  EXPECT_EQ(tile.stderrText.find("validation"), std::string::npos) << tile.stderrText;
  const Image full = readImage(out("full.png"));
  EXPECT_GT(full.coverage(), 0.1);
  EXPECT_IMAGES_EQUAL(cropImage(full, {30, 20, 50, 40}), readImage(out("tile.png")), "cli_tile");

  std::vector<Image> slabs;
  for (int i = 0; i < 3; ++i) {
    const std::string name = "slab" + std::to_string(i) + ".exr";
    ASSERT_EQ(run(std::string(kScene) + " --slab " + std::to_string(i) + "/3 --out " + out(name.c_str())).exitCode, 0);
    slabs.push_back(convertImage(readImage(out(name.c_str())), PixelFormat::Rgba8));
  }
  EXPECT_IMAGES_EQUAL(full, compositeBackToFront(slabs), "cli_slabs");
  const Image depth = readImage(out("full_z.exr"));
  ASSERT_TRUE(depth.hasDepth());
  EXPECT_EQ(depth.width(), 101u);
}

TEST_F(RenderCli, BadArgumentsFailClearlyAndWriteNothing) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"--size 0x10", "size"},
      {"--size 20000x100", "at most 16384 pixels"},
      {"--size 100x80 --tile 90,0,20,10", "outside"},
      {"--tile 0,0,0,5", "empty"},
      {"--slab 3/3", "out of range"},
      {"--slab 0/0", "out of range"},
      {"--slab 1/2 --slab-range 1,2", "excludes"},
      {"--slab-range 5,2", "NEAR < FAR"},
      {"--builtin teapot", "unknown builtin"},
      {"--format rgb565", "format"},
      {"--view 0,0,-1", "view"},
      {"--triangles 0", "positive"},
      {"--no-such-flag", "no-such-flag"},
  };
  for (const auto& [args, expected] : cases) {
    const std::string triangles = args.find("--triangles") == std::string::npos ? "--triangles 2000 " : "";
    const RunResult r = run(triangles + args + " --out " + out("bad.exr") + " --depth-out " + out("bad_z.exr"));
    EXPECT_NE(r.exitCode, 0) << args;
    EXPECT_NE(r.stderrText.find(expected), std::string::npos) << args << " printed: " << r.stderrText;
    EXPECT_EQ(fileCount(), 0u) << args << " left a file behind";
  }
  const RunResult badOut = run("--triangles 2000 --out " + out("frame.tiff"));
  EXPECT_EQ(badOut.exitCode, 2);
  EXPECT_EQ(fileCount(), 0u);
}

// Under an address-space limit (ulimit -v, as batch schedulers set), a frame whose
// buffers cannot fit is refused before the scene is built, with exit 2, naming numbers.
TEST_F(RenderCli, FramesThatCannotFitInMemoryAreRefusedBeforeWork) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  GTEST_SKIP() << "a sanitizer's shadow memory does not start under a 3 GB address-space limit";
#endif
  const std::string limited = std::string("--as=3000000000 ") + SORTBOTH_RENDER_EXE + " --triangles 2000 ";
  const RunResult fits = runTool("/usr/bin/prlimit", limited + "--size 640x480 --out " + out("fits.png"), folder_);
  ASSERT_EQ(fits.exitCode, 0) << fits.stderrText;
  std::filesystem::remove(out("fits.png"));
  const RunResult big = runTool("/usr/bin/prlimit", limited + "--size 16000x16000 --out " + out("big.png"), folder_);
  EXPECT_EQ(big.exitCode, 2) << big.stderrText;
  EXPECT_NE(big.stderrText.find("a 16000x16000 frame's buffers need about 13.3 GB, more than the"), std::string::npos)
      << big.stderrText;
  EXPECT_EQ(fileCount(), 0u);
}

TEST_F(RenderCli, InfoPrintsOneJsonObjectAndBadModelsFail) {
  const std::string pdb = std::string(SORTBOTH_TEST_DATA) + "/molecules/1hpv.pdb";
  const std::string command =
      "'" + std::string(SORTBOTH_RENDER_EXE) + "' '" + pdb + "' --info > '" + out("info.json") + "'";
  ASSERT_EQ(std::system(command.c_str()), 0);
  std::ifstream in(out("info.json"));
  std::string line;
  std::getline(in, line);
  for (const char* key : {"\"file\"", "\"triangles\":130480", "\"groups\"", "\"atoms\":1631", "\"bounds\":[["}) {
    EXPECT_NE(line.find(key), std::string::npos) << key << " in " << line;
  }
  fs::remove(out("info.json"));
  const std::string corpus = std::string(SORTBOTH_TEST_DATA) + "/malformed_gltf/assimp/";
  for (const std::string& bad : {corpus + "RecursiveNodes/RecursiveNodes.gltf",
                                 corpus + "IndexOutOfRange/IndexOutOfRange.gltf", std::string("/no/such/model.glb")}) {
    const RunResult r = run("'" + bad + "' --out " + out("bad.png"));
    EXPECT_EQ(r.exitCode, 1) << bad;
    EXPECT_NE(r.stderrText.find(fs::path(bad).filename().string()), std::string::npos) << r.stderrText;
    EXPECT_EQ(fileCount(), 0u);
  }
}

// The bundled default molecule is a PDB: the molecule options apply to it, and options
// that a model cannot use are refused (exit 2), never dropped.
TEST_F(RenderCli, MoleculeOptionsApplyToTheBundledMoleculeAndOthersAreRefused) {
  const auto info = [&](const std::string& args) {
    const RunResult r = run("--info " + args);
    EXPECT_EQ(r.exitCode, 0) << args << ": " << r.stderrText;
    return nlohmann::json::parse(r.stdoutText);
  };
  const nlohmann::json coarse = info("--detail 0");
  EXPECT_EQ(coarse["atoms"], 1631);
  EXPECT_EQ(coarse["triangles"], 1631 * 20);
  EXPECT_LT(info("--detail 0 --no-waters")["atoms"].get<int>(), 1631);
  EXPECT_GT(info("--detail 0 --bonds")["triangles"].get<int>(), 1631 * 20);
  const nlohmann::json bigger = info("--detail 0 --radius-scale 2");
  EXPECT_GT(bigger["bounds"][1][0].get<double>() - bigger["bounds"][0][0].get<double>(),
            coarse["bounds"][1][0].get<double>() - coarse["bounds"][0][0].get<double>());
  EXPECT_EQ(info("--builtin molecule --triangles 2000 --seed 7")["file"], "builtin:molecule");
  const std::vector<std::pair<std::string, std::string>> refused{
      {"--builtin molecule --detail 2", "--detail: molecule options apply to molecule files and --builtin 1hpv"},
      {"--builtin translucent --bonds --no-waters", "--no-waters, --bonds: molecule options apply"},
      {"--seed 5", "--seed varies the synthetic scenes"},
      {"'" + std::string(SORTBOTH_TEST_DATA) + "/molecules/1hpv.pdb' --seed 5", "--seed varies the synthetic scenes"},
  };
  for (const auto& [args, expected] : refused) {
    const RunResult r = run("--info " + args);
    EXPECT_EQ(r.exitCode, 2) << args;
    EXPECT_NE(r.stderrText.find(expected), std::string::npos) << args << " printed: " << r.stderrText;
  }
}

TEST_F(RenderCli, HelpDocumentsEveryOption) {
  const std::string command = "'" + std::string(SORTBOTH_RENDER_EXE) + "' --help > '" + out("help.txt") + "'";
  ASSERT_EQ(std::system(command.c_str()), 0);
  std::ifstream in(out("help.txt"));
  std::stringstream text;
  text << in.rdbuf();
  for (const char* option :
       {"--builtin", "--triangles", "--size", "--out", "--tile", "--slab", "--slab-range", "--depth-out", "--view",
        "--format", "--info", "--detail", "--no-waters", "--bonds", "SB_VALIDATION"}) {
    EXPECT_NE(text.str().find(option), std::string::npos) << option;
  }
}

}  // namespace
}  // namespace sb::test

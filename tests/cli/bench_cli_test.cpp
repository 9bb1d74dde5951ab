// sortboth-bench simulate / plan as a user runs them: a small virtual cluster writes its
// modelled JSON line, the planner prints its layout, and bad input fails clearly.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "support/run_command.hpp"
#include "support/temp_folder.hpp"

namespace sb::test {
namespace {

class BenchCli : public TempFolderTest {
 protected:
  RunResult run(const std::string& args) { return runTool(SORTBOTH_BENCH_EXE, args, folder_); }
};

constexpr const char* kSmall = "--builtin molecule --triangles 8000 --size 96x72 --frames 1";

TEST_F(BenchCli, SimulateRunWritesAModelledLinePerNetwork) {
  const RunResult r =
      run(std::string("simulate run ") + kSmall +
          " --mode sort-both --layout 2x2 --network 2004,modern --sparse off --display-compression none --json " +
          out("run.jsonl"));
  ASSERT_EQ(r.exitCode, 0) << r.stderrText;
  EXPECT_NE(r.stderrText.find("MODELLED"), std::string::npos);
  std::ifstream in(out("run.jsonl"));
  std::vector<nlohmann::json> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(lines.size(), 2u);
  for (const auto& j : lines) {
    EXPECT_EQ(j["mode"], "sort-both");
    EXPECT_EQ(j["nodes"], 4);
    EXPECT_EQ(j["clusters"], 2);
    EXPECT_TRUE(j["modelled"].get<bool>());
    EXPECT_GT(j["server_ms"].get<double>(), 0);
    EXPECT_GE(j["frame_ms"].get<double>(), j["server_ms"].get<double>());
    EXPECT_EQ(j["pixel_bytes"].get<double>(), 2.0 * 96 * 72 * 4);  // dense: two layers of each tile leave their nodes
    EXPECT_EQ(j["bytes_to_display"].get<double>(), 96.0 * 72 * 4);
    EXPECT_NEAR(j["fps_end_to_end"].get<double>(), 1000.0 / j["frame_ms"].get<double>(),
                0.01 * j["fps_end_to_end"].get<double>());
    EXPECT_GE(j["fps_end_to_end_depth2"].get<double>(), j["fps_end_to_end"].get<double>() * 0.9999);
  }
  EXPECT_EQ(lines[0]["network"], "2004");
  EXPECT_GT(lines[0]["frame_ms"].get<double>(), lines[1]["frame_ms"].get<double>());  // the slower network
}

TEST_F(BenchCli, PlanPrintsEveryDivisorAndALayout) {
  const RunResult r = run("plan --model-only --nodes 12 --builtin molecule --triangles 8000 --size 96x72 --frames 1");
  ASSERT_EQ(r.exitCode, 0) << r.stderrText;
  for (const char* k : {"   1 ", "   2 ", "   3 ", "   4 ", "   6 ", "  12 "})
    EXPECT_NE(r.stdoutText.find(k), std::string::npos) << k;
  EXPECT_NE(r.stdoutText.find("planner: "), std::string::npos) << r.stdoutText;
}

TEST_F(BenchCli, BadInputFailsWithOneClearMessage) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"simulate speedup --network 1999", "unknown network preset"},
      {"simulate speedup --nodes 300", "at most 256"},
      {"simulate run --layout 0x2", "invalid layout"},
      {"simulate run --mode sideways", "unknown mode"},
      {"simulate heterogeneous --capabilities 1,x", "invalid weight list"},
      {"simulate layouts --nodes 4,8", "one --nodes value"},
      {"plan --model-only --calibration /no/such/model.json", "cannot read the performance model"},
      {"simulate speedup /no/such/file.pdb", "no such file"},
      // Accepted by the sibling subcommands, refused where they cannot apply:
      {"simulate imbalance --network modern", "--network: simulate imbalance and overlap only partition"},
      {"simulate overlap --schedule radix-k --sparse off", "--schedule, --sparse: simulate imbalance and overlap"},
      {"plan --model-only --network 2004,modern", "plan takes one --network, not '2004,modern'"},
      {"simulate speedup --seed 3", "--seed varies the synthetic scenes"},
  };
  for (const auto& [args, expected] : cases) {
    const RunResult r = run(args + " --triangles 2000 --frames 1 --size 64x48");
    EXPECT_NE(r.exitCode, 0) << args;
    EXPECT_NE(r.stderrText.find(expected), std::string::npos) << args << " printed: " << r.stderrText;
  }
  const RunResult composite = run("composite --mode sideways --layers 2 --size 64x48");  // was silently run as over
  EXPECT_NE(composite.exitCode, 0);
  EXPECT_NE(composite.stderrText.find("invalid mode list"), std::string::npos) << composite.stderrText;
}

}  // namespace
}  // namespace sb::test

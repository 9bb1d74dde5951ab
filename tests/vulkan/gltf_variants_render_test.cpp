// Compressed and quantized glTF render like the plain file within a stated tolerance:
// quantization moves vertices by up to half a step, which moves edges by a pixel here and
// there (docs/exactness.md, "Quantized glTF").
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "sortboth/model_loading.hpp"
#include "sortboth/renderer.hpp"
#include "support/gltf_variants.hpp"
#include "support/temp_folder.hpp"
#include "support/test_scenes.hpp"
#include "support/vulkan_test.hpp"

namespace sb::test {
namespace {

class GltfVariantsRender : public VulkanTest {};

TEST_F(GltfVariantsRender, CompressedAndQuantizedFramesMatchThePlainFrame) {
  ASSERT_TRUE(haveProgram("gltfpack") && haveProgram("draco_transcoder"))
      << "gltfpack and draco_transcoder: run scripts/install-deps";
  const std::filesystem::path folder = std::filesystem::temp_directory_path() / "sortboth-gltf-variants-render";
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  const std::string plainFile = (folder / "molecule.glb").string();
  writeGltf(moleculeDocument(20000), plainFile, GltfContainer::Binary);
  const Scene plain = loadModel(plainFile);
  const Camera camera = cameraFor(plain, 200, 150);  // one camera for all: from the plain bounds
  Renderer plainRenderer(device(), plain);
  const Image expected = plainRenderer.render(camera, frameRequest(200, 150));
  ASSERT_GT(expected.coverage(), 0.1);
  // Pixels allowed to differ by more than 16/255 (moved edges), as a share of the frame;
  // smaller differences are shading from quantized normals (docs/exactness.md).
  const std::vector<std::tuple<std::string, std::string, double>> variants{
      {"draco", "draco_transcoder -i '" + plainFile + "' -o '" + (folder / "draco.glb").string() + "'", 0.005},
      {"meshopt", "gltfpack -i '" + plainFile + "' -o '" + (folder / "meshopt.glb").string() + "' -c", 0.002},
      {"quantized", "gltfpack -i '" + plainFile + "' -o '" + (folder / "quantized.glb").string() + "'", 0.002},
  };
  for (const auto& [name, command, allowed] : variants) {
    ASSERT_TRUE(runQuietly(command)) << command;
    const Scene variant = loadModel(folder / (name + ".glb"));
    Renderer renderer(device(), variant);
    const Image actual = renderer.render(camera, frameRequest(200, 150));
    ASSERT_TRUE(compareImages(expected, actual).sameShape);
    uint64_t moved = 0, shaded = 0;
    for (uint32_t y = 0; y < expected.height(); ++y)
      for (uint32_t x = 0; x < expected.width(); ++x) {
        int worst = 0;
        for (int c = 0; c < 4; ++c)
          worst = std::max(worst, std::abs(int(expected.pixel(x, y)[c]) - int(actual.pixel(x, y)[c])));
        moved += worst > 16;
        shaded += worst > 0 && worst <= 16;
      }
    const double share = double(moved) / double(expected.pixelCount());
    std::printf("%s: %.2f %% of pixels differ by more than 16/255, %.2f %% by less\n", name.c_str(), 100 * share,
                100.0 * double(shaded) / double(expected.pixelCount()));
    EXPECT_LT(share, allowed) << name;
    EXPECT_NEAR(actual.coverage(), expected.coverage(), 0.01) << name;
  }
  std::filesystem::remove_all(folder);
}

}  // namespace
}  // namespace sb::test

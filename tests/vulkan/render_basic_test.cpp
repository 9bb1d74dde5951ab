// A rendered frame is a real picture, deterministic, and the group-list interface
// draws exactly what it is given.
#include <gtest/gtest.h>

#include <filesystem>
#include <numeric>
#include <set>

#include "sortboth/error.hpp"
#include "sortboth/model_loading.hpp"
#include "support/image_expectations.hpp"
#include "support/test_scenes.hpp"
#include "support/vulkan_test.hpp"

namespace sb::test {
namespace {

class RenderBasic : public VulkanTest {};

TEST_F(RenderBasic, FrameHasExpectedCoverageAndLitColours) {
  const Scene scene = smallMolecule();
  Renderer renderer(device(), scene);
  const Image image = renderer.render(cameraFor(scene, 201, 151), frameRequest(201, 151));
  ASSERT_EQ(image.width(), 201u);
  const double coverage = image.coverage();
  EXPECT_GT(coverage, 0.15);
  EXPECT_LT(coverage, 0.85);
  std::set<uint32_t> colours;
  uint32_t brightest = 0, darkest = 255;
  for (uint32_t y = 0; y < image.height(); ++y) {
    for (uint32_t x = 0; x < image.width(); ++x) {
      const uint8_t* p = image.pixel(x, y);
      ASSERT_TRUE(p[3] == 0 || p[3] == 255) << "opaque scene: alpha is 0 or 1";
      if (p[3] == 0) {
        ASSERT_EQ(p[0] | p[1] | p[2], 0) << "empty pixels are transparent black";
        continue;
      }
      colours.insert(uint32_t{p[0]} | uint32_t{p[1]} << 8 | uint32_t{p[2]} << 16);
      brightest = std::max<uint32_t>(brightest, std::max({p[0], p[1], p[2]}));
      darkest = std::min<uint32_t>(darkest, std::max({p[0], p[1], p[2]}));
    }
  }
  EXPECT_GT(colours.size(), 100u) << "CPK colours times Lambert shading";
  EXPECT_GT(brightest, 200u) << "faces towards the headlight are bright";
  EXPECT_LT(darkest, 120u) << "silhouettes fall towards the ambient level";
  EXPECT_EQ(renderer.lastStats().trianglesDrawn, scene.triangleCount());
  // Every vertex is shaded at least once, and at most once per corner drawn.
  const uint64_t invocations = renderer.lastStats().vertexShaderInvocations;
  if (invocations > 0) {  // devices without pipeline statistics report 0
    EXPECT_GE(invocations, scene.vertices.size());
    EXPECT_LE(invocations, 3 * scene.triangleCount());
  }
}

TEST_F(RenderBasic, SameFrameTwiceIsIdentical) {
  const Scene scene = smallMolecule("translucent");
  Renderer renderer(device(), scene);
  const Camera camera = cameraFor(scene, 97, 83);
  const Image a = renderer.render(camera, frameRequest(97, 83, PixelFormat::Rgba16F));
  const Image b = renderer.render(camera, frameRequest(97, 83, PixelFormat::Rgba16F));
  EXPECT_IMAGES_EQUAL(a, b, "render_twice");
}

TEST_F(RenderBasic, AllGroupsByListEqualsTheWholeSceneAndNoGroupsIsEmpty) {
  const Scene scene = smallMolecule();
  Renderer renderer(device(), scene);
  const Camera camera = cameraFor(scene, 120, 90);
  const Image whole = renderer.render(camera, frameRequest(120, 90));
  RenderRequest listed = frameRequest(120, 90);
  listed.groups.emplace();
  for (uint32_t id = static_cast<uint32_t>(scene.groups.size()); id-- > 0;) listed.groups->push_back(id);  // any order
  listed.groups->push_back(0);  // and duplicates
  EXPECT_IMAGES_EQUAL(whole, renderer.render(camera, listed), "group_list_all");
  RenderRequest none = frameRequest(120, 90);
  none.groups.emplace();
  EXPECT_EQ(renderer.render(camera, none).coverage(), 0.0);
  RenderRequest half = frameRequest(120, 90);
  half.groups = std::vector<uint32_t>{};
  for (uint32_t id = 0; id < scene.groups.size(); id += 2) half.groups->push_back(id);
  const Image partial = renderer.render(camera, half);
  EXPECT_GT(partial.coverage(), 0.0);
  EXPECT_LT(partial.coverage(), whole.coverage());
}

TEST_F(RenderBasic, ImpossibleRequestsAreInvalidArguments) {
  const Scene scene = smallMolecule("molecule", 2000);
  Renderer renderer(device(), scene);
  const Camera camera = cameraFor(scene, 64, 48);
  auto expectInvalid = [&](const RenderRequest& r, const char* what) {
    try {
      renderer.render(camera, r);
      ADD_FAILURE() << what << ": no error";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::InvalidArgument) << what;
    }
  };
  expectInvalid(frameRequest(0, 48), "zero width");
  RenderRequest outside = frameRequest(64, 48);
  outside.tile = Rect{60, 0, 5, 10};
  expectInvalid(outside, "tile outside");
  RenderRequest empty = frameRequest(64, 48);
  empty.tile = Rect{0, 0, 0, 10};
  expectInvalid(empty, "empty tile");
  RenderRequest reversed = frameRequest(64, 48);
  reversed.slab = {0.6f, 0.4f};
  expectInvalid(reversed, "reversed slab");
  RenderRequest badGroup = frameRequest(64, 48);
  badGroup.groups = std::vector<uint32_t>{static_cast<uint32_t>(scene.groups.size())};
  expectInvalid(badGroup, "missing group");
  expectInvalid(frameRequest(1u << 20, 4), "beyond the device limit");
}

TEST_F(RenderBasic, LoadedModelByGroupListEqualsTheWholeModelAndTilesStayExact) {
  const Scene scene =
      loadMolecule(std::filesystem::path(SORTBOTH_TEST_DATA) / "molecules" / "1hpv.pdb", {.detail = 0}, 256);
  Renderer renderer(device(), scene);
  const Camera camera = cameraFor(scene, 131, 97, {10.0f, 30.0f, 0.8f});
  const Image whole = renderer.render(camera, frameRequest(131, 97));
  EXPECT_GT(whole.coverage(), 0.2);
  RenderRequest listed = frameRequest(131, 97);
  listed.groups = std::vector<uint32_t>(scene.groups.size());
  std::iota(listed.groups->begin(), listed.groups->end(), 0u);
  EXPECT_IMAGES_EQUAL(whole, renderer.render(camera, listed), "molecule_group_list");
  // Draw only the groups of the tree's first child: a partitioner's refinement unit.
  const GroupNode& half = scene.groupTree[static_cast<size_t>(scene.groupTree[0].children[0])];
  listed.groups = std::vector<uint32_t>(half.groupCount);
  std::iota(listed.groups->begin(), listed.groups->end(), half.firstGroup);
  const Image part = renderer.render(camera, listed);
  EXPECT_EQ(renderer.lastStats().trianglesDrawn <= half.triangles, true);
  EXPECT_LT(part.coverage(), whole.coverage());
  Image stitched(131, 97);
  for (const Rect& tile : {Rect{0, 0, 65, 97}, Rect{65, 0, 66, 40}, Rect{65, 40, 66, 57}}) {
    RenderRequest r = frameRequest(131, 97);
    r.tile = tile;
    pasteTile(stitched, renderer.render(camera, r), tile.x, tile.y);
  }
  EXPECT_IMAGES_EQUAL(whole, stitched, "molecule_tiles");
}

TEST_F(RenderBasic, BrokenScenesAreRefusedBeforeUpload) {
  Scene scene = smallMolecule("molecule", 200);
  scene.indices[0] = 1u << 30;
  EXPECT_THROW(Renderer(device(), scene), Error);
}

}  // namespace
}  // namespace sb::test

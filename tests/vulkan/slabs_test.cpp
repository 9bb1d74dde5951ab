// Sort-last exactness: depth slabs composited back to front with over equal the full
// render bit for bit for opaque scenes; translucent scenes within a stated tolerance.
#include <gtest/gtest.h>

#include <algorithm>
#include <mutex>
#include <string>

#include "sortboth/composite.hpp"
#include "support/image_expectations.hpp"
#include "support/test_scenes.hpp"
#include "support/vulkan_test.hpp"

namespace sb::test {
namespace {

struct SlabCase {
  uint32_t slabs;
  PixelFormat format;
};

std::string caseName(const SlabCase& c) { return std::to_string(c.slabs) + "_" + pixelFormatName(c.format); }
void PrintTo(const SlabCase& c, std::ostream* out) { *out << caseName(c); }

// Renders every slab of (tile of) a frame, nearest first.
std::vector<Image> renderSlabs(Renderer& renderer, const Scene& scene, const Camera& camera, RenderRequest request,
                               uint32_t count, uint64_t* culledTriangles = nullptr) {
  std::vector<Image> layers;
  for (uint32_t i = 0; i < count; ++i) {
    request.slab = equalSlab(camera, scene.bounds, i, count);
    layers.push_back(renderer.render(camera, request));
    if (culledTriangles) *culledTriangles += scene.triangleCount() - renderer.lastStats().trianglesDrawn;
  }
  return layers;
}

class OpaqueSlabs : public VulkanTest, public ::testing::WithParamInterface<SlabCase> {};

TEST_P(OpaqueSlabs, CompositedBackToFrontEqualTheFullRender) {
  const Scene scene = smallMolecule();
  Renderer renderer(device(), scene);
  const Camera camera = cameraFor(scene, 161, 121);
  const RenderRequest request = frameRequest(161, 121, GetParam().format);
  const Image full = renderer.render(camera, request);
  uint64_t culled = 0;
  const std::vector<Image> layers = renderSlabs(renderer, scene, camera, request, GetParam().slabs, &culled);
  // Equal divisions of the bounding box: the outermost slabs may be empty, most are not.
  const auto filled = std::count_if(layers.begin(), layers.end(), [](const Image& l) { return l.coverage() > 0.0; });
  EXPECT_GE(static_cast<uint32_t>(filled), (GetParam().slabs + 1) / 2);
  EXPECT_IMAGES_EQUAL(full, compositeBackToFront(layers), "slabs_" + caseName(GetParam()));
  EXPECT_GT(culled, 0u) << "slab culling should skip groups that cannot reach a slab";
}

INSTANTIATE_TEST_SUITE_P(Counts, OpaqueSlabs,
                         ::testing::Values(SlabCase{2, PixelFormat::Rgba8}, SlabCase{3, PixelFormat::Rgba8},
                                           SlabCase{5, PixelFormat::Rgba8}, SlabCase{8, PixelFormat::Rgba8},
                                           SlabCase{3, PixelFormat::Rgba16F}, SlabCase{8, PixelFormat::Rgba16F}),
                         [](const ::testing::TestParamInfo<SlabCase>& p) { return caseName(p.param); });

class SlabsOfTiles : public VulkanTest {};

TEST_F(SlabsOfTiles, SortBothDecompositionIsExact) {
  // Each tile split into slabs (the sort-both layout) still rebuilds the frame exactly.
  const Scene scene = smallMolecule();
  Renderer renderer(device(), scene);
  const Camera camera = cameraFor(scene, 161, 121, {200.0f, -30.0f, 0.8f});
  const Image full = renderer.render(camera, frameRequest(161, 121));
  Image stitched(161, 121);
  const std::vector<std::pair<Rect, uint32_t>> tiles{{{0, 0, 80, 121}, 3}, {{80, 0, 81, 50}, 2}, {{80, 50, 81, 71}, 5}};
  for (const auto& [tile, slabs] : tiles) {
    RenderRequest request = frameRequest(161, 121);
    request.tile = tile;
    pasteTile(stitched, compositeBackToFront(renderSlabs(renderer, scene, camera, request, slabs)), tile.x, tile.y);
  }
  EXPECT_IMAGES_EQUAL(full, stitched, "slabs_of_tiles");
}

class TranslucentSlabs : public VulkanTest, public ::testing::WithParamInterface<SlabCase> {};

// Translucent scenes are not bit-exact, for two reasons. (1) Rounding: one render
// blends every translucent fragment into the framebuffer, while slabs are rounded to
// the target format per slab and again when composited; measured here this moves
// 0.3-0.7 % of pixels by at most 1/255 (RGBA8) or 0.5/255 (RGBA16F). (2) Order: a single
// render sorts translucent groups back to front by box centre, which disagrees with
// per-pixel depth where groups interpenetrate; across slab boundaries the composite
// follows true depth instead. That moved at most 13 of 19,481 pixels (0.07 %) by up to
// 44/255. The tolerance: everything within one 8-bit step except at most 0.3 % of pixels.
constexpr float kTranslucentClose = 1.0f / 255.0f + 1e-6f;
constexpr double kTranslucentFarShare = 0.003;

TEST_P(TranslucentSlabs, CompositedSlabsStayWithinTheTranslucencyTolerance) {
  const Scene scene = smallMolecule("translucent");
  Renderer renderer(device(), scene);
  const Camera camera = cameraFor(scene, 161, 121);
  const RenderRequest request = frameRequest(161, 121, GetParam().format);
  const Image full = renderer.render(camera, request);
  const Image composited = compositeBackToFront(renderSlabs(renderer, scene, camera, request, GetParam().slabs));
  EXPECT_FALSE(compareImages(full, composited).differingPixels == full.pixelCount()) << "sanity: mostly equal";
  EXPECT_TRUE(imagesMatch(full, composited, "translucent_" + caseName(GetParam()),
                          {.close = kTranslucentClose, .farShare = kTranslucentFarShare}));
}

INSTANTIATE_TEST_SUITE_P(Counts, TranslucentSlabs,
                         ::testing::Values(SlabCase{2, PixelFormat::Rgba8}, SlabCase{5, PixelFormat::Rgba8},
                                           SlabCase{8, PixelFormat::Rgba8}, SlabCase{2, PixelFormat::Rgba16F},
                                           SlabCase{8, PixelFormat::Rgba16F}),
                         [](const ::testing::TestParamInfo<SlabCase>& p) { return caseName(p.param); });

}  // namespace
}  // namespace sb::test

namespace sb::test {
namespace {

class ScheduledSlabs : public VulkanTest {};

// Sort-last end to end: each in-process rank renders its slab, every schedule composites,
// and the gathered tile is the single-node render, bit for bit (opaque).
TEST_F(ScheduledSlabs, EverySchedulesCompositeOfRenderedSlabsEqualsTheFullRender) {
  const Scene scene = smallMolecule();
  Renderer renderer(device(), scene);
  const Camera camera = cameraFor(scene, 151, 113);
  const RenderRequest request = frameRequest(151, 113);
  const Image full = renderer.render(camera, request);
  for (uint32_t n : {3u, 5u}) {
    const std::vector<Image> slabs = renderSlabs(renderer, scene, camera, request, n);  // one per rank, nearest first
    for (const std::string& name : scheduleNames()) {
      Image gathered;
      std::mutex m;
      runInProcess(static_cast<int>(n), [&](Transport& t) {
        CompositeResult r = makeSchedule(name)->run(t, {.layer = &slabs[size_t(t.rank())], .gatherRank = 0});
        if (t.rank() == 0) {
          std::lock_guard lock(m);
          gathered = std::move(*r.image);
        }
      });
      EXPECT_IMAGES_EQUAL(full, gathered, "scheduled_slabs_" + name + "_" + std::to_string(n));
    }
  }
}

}  // namespace
}  // namespace sb::test

namespace sb::test {
namespace {

class SlabWork : public VulkanTest {};

// What a slab render leaves out must not change it: runs wholly inside the slab skip the
// fragment test, triangles wholly outside it are culled before rasterisation, and both
// the single slabs and their composite stay bit for bit.
TEST_F(SlabWork, InsideRunsSkipTheFragmentTestOutsideTrianglesAreCulledAndNothingChanges) {
  const Scene scene = smallMolecule("molecule", 120000);
  Renderer renderer(device(), scene);
  const Camera camera = cameraFor(scene, 161, 121);
  RenderRequest request = frameRequest(161, 121);
  const Image full = renderer.render(camera, request);
  EXPECT_EQ(renderer.lastStats().trianglesSlabTested, 0u) << "a whole-frame render has no slab test";
  for (uint32_t count : {2u, 5u}) {
    std::vector<Image> layers;
    uint64_t drawn = 0, tested = 0;
    for (uint32_t i = 0; i < count; ++i) {
      request.slab = equalSlab(camera, scene.bounds, i, count);
      request.cullOutsideSlab = false;
      const Image unculled = renderer.render(camera, request);
      request.cullOutsideSlab = true;
      request.readDepth = true;
      Image layer = renderer.render(camera, request);
      request.readDepth = false;
      drawn += renderer.lastStats().trianglesDrawn;
      tested += renderer.lastStats().trianglesSlabTested;
      // A run wrongly taken as inside would leave fragments outside the slab.
      uint64_t outside = 0;
      for (float z : layer.depth()) outside += z != 1.0f && (z < request.slab.front || z >= request.slab.back);
      EXPECT_EQ(outside, 0u) << "slab " << i << " of " << count;
      layer.depth().clear();
      EXPECT_IMAGES_EQUAL(unculled, layer, "slab_cull_" + std::to_string(count) + "_" + std::to_string(i));
      layers.push_back(std::move(layer));
    }
    EXPECT_GT(tested, 0u) << "runs across the boundaries need the test";
    EXPECT_LT(tested, drawn) << "stretches of runs inside one slab skip it";
    EXPECT_IMAGES_EQUAL(full, compositeBackToFront(layers), "slab_work_" + std::to_string(count));
  }
  // Translucent slabs blend in the same order either way: bit for bit too.
  const Scene translucent = smallMolecule("translucent", 120000);
  Renderer blended(device(), translucent);
  for (uint32_t i = 0; i < 3; ++i) {
    request.slab = equalSlab(camera, translucent.bounds, i, 3);
    request.cullOutsideSlab = false;
    const Image unculled = blended.render(camera, request);
    request.cullOutsideSlab = true;
    EXPECT_IMAGES_EQUAL(unculled, blended.render(camera, request), "translucent_slab_cull_" + std::to_string(i));
  }
}

}  // namespace
}  // namespace sb::test

// Sort-first exactness: tiles rendered separately and stitched equal the full frame
// bit for bit, for regular and uneven grids, at even and odd frame sizes.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "sortboth/partition.hpp"
#include "support/image_expectations.hpp"
#include "support/test_scenes.hpp"
#include "support/vulkan_test.hpp"

namespace sb::test {
namespace {

// Tiles between consecutive cuts (each list starts at 0 and ends at the frame size).
std::vector<Rect> tilesFromCuts(const std::vector<uint32_t>& xs, const std::vector<uint32_t>& ys) {
  std::vector<Rect> tiles;
  for (size_t j = 0; j + 1 < ys.size(); ++j)
    for (size_t i = 0; i + 1 < xs.size(); ++i) tiles.push_back({xs[i], ys[j], xs[i + 1] - xs[i], ys[j + 1] - ys[j]});
  return tiles;
}

std::vector<uint32_t> evenCuts(uint32_t size, uint32_t parts) {
  std::vector<uint32_t> cuts;
  for (uint32_t i = 0; i <= parts; ++i) cuts.push_back(size * i / parts);
  return cuts;
}

struct TileCase {
  std::string name;
  uint32_t width, height;
  std::vector<uint32_t> xs, ys;
  PixelFormat format = PixelFormat::Rgba8;
  const char* scene = "molecule";
};

// Readable test names in ctest (the default prints the struct's bytes, pointers included).
void PrintTo(const TileCase& c, std::ostream* out) { *out << c.name; }

class Tiles : public VulkanTest, public ::testing::WithParamInterface<TileCase> {};

TEST_P(Tiles, StitchedTilesEqualTheFullFrame) {
  const TileCase& c = GetParam();
  const Scene scene = smallMolecule(c.scene);
  Renderer renderer(device(), scene);
  const Camera camera = cameraFor(scene, c.width, c.height);
  RenderRequest request = frameRequest(c.width, c.height, c.format);
  request.readDepth = true;
  const Image full = renderer.render(camera, request);
  Image stitched(c.width, c.height, c.format);
  uint32_t culledSomewhere = 0;
  for (const Rect& tile : tilesFromCuts(c.xs, c.ys)) {
    request.tile = tile;
    const Image part = renderer.render(camera, request);
    ASSERT_EQ(part.width(), tile.width);
    ASSERT_EQ(part.height(), tile.height);
    culledSomewhere += renderer.lastStats().trianglesDrawn < scene.triangleCount() ? 1 : 0;
    pasteTile(stitched, part, tile.x, tile.y);
  }
  EXPECT_IMAGES_EQUAL(full, stitched, "tiles_" + c.name);
  EXPECT_EQ(compareImages(full, stitched).depthDifferingPixels, 0u);
  EXPECT_GT(culledSomewhere, 0u) << "tile culling should skip groups in some tiles";
}

INSTANTIATE_TEST_SUITE_P(Grids, Tiles,
                         ::testing::Values(TileCase{"2x2_even", 160, 120, evenCuts(160, 2), evenCuts(120, 2)},
                                           TileCase{"2x2_odd", 161, 121, evenCuts(161, 2), evenCuts(121, 2)},
                                           TileCase{"3x5_odd", 161, 121, evenCuts(161, 3), evenCuts(121, 5)},
                                           TileCase{"3x5_even", 160, 120, evenCuts(160, 3), evenCuts(120, 5)},
                                           TileCase{"uneven_odd", 161, 121, {0, 1, 37, 100, 161}, {0, 60, 61, 121}},
                                           TileCase{"uneven_even", 200, 150, {0, 13, 14, 150, 200}, {0, 1, 99, 150}},
                                           TileCase{"2x2_half", 161, 121, evenCuts(161, 2), evenCuts(121, 2),
                                                    PixelFormat::Rgba16F},
                                           TileCase{"3x5_translucent", 161, 121, evenCuts(161, 3), evenCuts(121, 5),
                                                    PixelFormat::Rgba8, "translucent"}),
                         [](const ::testing::TestParamInfo<TileCase>& p) { return p.param.name; });

// What the cost cells are for: a tile's estimated cost follows the triangles the renderer
// keeps after culling runs to the tile, far closer than pieces of whole group boxes do.
TEST_F(VulkanTest, CostCellsPredictTheTrianglesATileDraws) {
  const Scene scene = makeBuiltinScene("molecule", {.triangles = 120000, .seed = 3, .groupSize = 2000});
  const uint32_t w = 320, h = 240;
  const Camera camera = cameraFor(scene, w, h);
  Renderer renderer(device(), scene);
  // The spread (coefficient of variation) of drawn / estimated over the tiles: a constant
  // bias would not unbalance anything, a spread does.
  auto spread = [&](bool cells) {
    PartitionRequest request{.frameWidth = w, .frameHeight = h, .camera = &camera, .scene = &scene, .nodes = 16};
    request.options.costCells = cells;
    request.options.subBoxesPerAxis = 4;
    const Partition p = makePartitioner("dpbp")->partition(request);
    double sum = 0, squares = 0;
    for (const NodeWork& node : p.nodes) {
      RenderRequest r = frameRequest(w, h);
      r.tile = node.rects[0];
      r.groups = node.groups;
      renderer.render(camera, r);
      const double ratio = double(renderer.lastStats().trianglesDrawn) / node.cost;
      sum += ratio;
      squares += ratio * ratio;
    }
    const double mean = sum / double(p.nodes.size());
    return std::sqrt(std::max(0.0, squares / double(p.nodes.size()) - mean * mean)) / mean;
  };
  const double pieces = spread(false), cells = spread(true);
  EXPECT_LT(cells, 0.5 * pieces) << "cells " << cells << ", pieces " << pieces;
}

}  // namespace
}  // namespace sb::test

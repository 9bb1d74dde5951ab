// Built-in scenes, spatial draw groups and scene validation.
#include <gtest/gtest.h>

#include <sys/resource.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <cstring>
#include <filesystem>
#include <limits>

#include "scene/memory_budget.hpp"
#include "sortboth/builtin_scenes.hpp"
#include "sortboth/error.hpp"
#include "sortboth/model_loading.hpp"

namespace sb {
namespace {

TEST(BuiltinScenes, SameSeedSameSceneOtherSeedOtherScene) {
  const Scene a = makeBuiltinScene("molecule", {.triangles = 20000, .seed = 7});
  const Scene b = makeBuiltinScene("molecule", {.triangles = 20000, .seed = 7});
  const Scene c = makeBuiltinScene("molecule", {.triangles = 20000, .seed = 8});
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  EXPECT_EQ(0, std::memcmp(a.vertices.data(), b.vertices.data(), a.vertices.size() * sizeof(Vertex)));
  EXPECT_EQ(a.indices, b.indices);
  EXPECT_NE(0, std::memcmp(a.vertices.data(), c.vertices.data(), a.vertices.size() * sizeof(Vertex)));
}

TEST(BuiltinScenes, TriangleTotalIsTheClosestMultipleOfTheSphere) {
  EXPECT_EQ(makeBuiltinScene("molecule", {.triangles = 1450000}).triangleCount(), 1450000u);  // 80 per atom
  EXPECT_EQ(makeBuiltinScene("molecule", {.triangles = 100039}).triangleCount(), 100000u);
  EXPECT_EQ(makeBuiltinScene("molecule", {.triangles = 1009}).triangleCount(), 1000u);  // 20 per atom
  EXPECT_EQ(makeBuiltinScene("molecule", {.triangles = 1}).triangleCount(), 20u);
}

TEST(BuiltinScenes, TheBundledMoleculeIsThe1hpvFile) {
  const Scene bundled = makeBuiltinScene("1hpv", {.triangles = 100000, .groupSize = 1024});
  const Scene file =
      loadMolecule(std::filesystem::path(SORTBOTH_TEST_DATA) / "molecules" / "1hpv.pdb", {.triangles = 100000}, 1024);
  EXPECT_EQ(bundled.atomCount, 1631u);
  ASSERT_EQ(bundled.indices, file.indices);
  ASSERT_EQ(bundled.vertices.size(), file.vertices.size());
  for (size_t i = 0; i < bundled.vertices.size(); ++i)
    ASSERT_EQ(bundled.vertices[i].position, file.vertices[i].position);
}

TEST(BuiltinScenes, UnknownNameAndZeroTrianglesAreRejected) {
  EXPECT_THROW(makeBuiltinScene("teapot"), Error);
  EXPECT_THROW(makeBuiltinScene("molecule", {.triangles = 0}), Error);
}

TEST(BuiltinScenes, TranslucentVariantHasBothKindsOfGroups) {
  const Scene s = makeBuiltinScene("translucent", {.triangles = 40000, .groupSize = 500});
  size_t translucent = 0;
  for (const DrawGroup& g : s.groups) {
    translucent += g.translucent;
    for (uint32_t i = g.firstIndex; i < g.firstIndex + g.indexCount; ++i) {
      const bool seeThrough = (s.vertices[s.indices[i]].color >> 24) < 255u;
      ASSERT_EQ(seeThrough, g.translucent) << "group mixes opaque and translucent triangles";
    }
  }
  EXPECT_GT(translucent, 0u);
  EXPECT_LT(translucent, s.groups.size());
}

TEST(SpatialGroups, RangesTileTheIndicesAndBoxesHoldTheirVertices) {
  const Scene s = makeBuiltinScene("molecule", {.triangles = 50000, .groupSize = 777});
  EXPECT_NO_THROW(s.validate());
  uint64_t triangles = 0;
  Aabb all;
  for (const DrawGroup& g : s.groups) {
    EXPECT_LE(g.triangleCount(), 777u);
    EXPECT_GT(g.triangleCount(), 777u / 2 - 1);
    triangles += g.triangleCount();
    for (uint32_t i = g.firstIndex; i < g.firstIndex + g.indexCount; ++i) {
      const glm::vec3 p = s.vertices[s.indices[i]].position;
      ASSERT_TRUE(glm::all(glm::greaterThanEqual(p, g.bounds.min)) && glm::all(glm::lessThanEqual(p, g.bounds.max)));
    }
    all.extend(g.bounds);
  }
  EXPECT_EQ(triangles, s.triangleCount());
  EXPECT_EQ(all.min, s.bounds.min);
  EXPECT_EQ(all.max, s.bounds.max);
}

TEST(SpatialGroups, GroupsAreSpatiallyCompact) {
  // Groups of a median split are much smaller than the scene: that is what makes culling work.
  const Scene s = makeBuiltinScene("molecule", {.triangles = 80000, .groupSize = 1000});
  double meanExtent = 0;
  for (const DrawGroup& g : s.groups) meanExtent += glm::length(g.bounds.extent());
  meanExtent /= static_cast<double>(s.groups.size());
  EXPECT_LT(meanExtent, 0.5 * glm::length(s.bounds.extent()));
}

TEST(SpatialGroups, SmallConnectedPiecesStayInOneGroup) {
  // The molecule's atoms share no vertices: a vertex used by two groups is an atom cut in two.
  const Scene s = makeBuiltinScene("molecule", {.triangles = 60000, .groupSize = 1000});
  std::vector<int64_t> groupOfVertex(s.vertices.size(), -1);
  for (size_t g = 0; g < s.groups.size(); ++g) {
    for (uint32_t i = s.groups[g].firstIndex; i < s.groups[g].firstIndex + s.groups[g].indexCount; ++i) {
      int64_t& owner = groupOfVertex[s.indices[i]];
      ASSERT_TRUE(owner < 0 || owner == int64_t(g))
          << "vertex " << s.indices[i] << " in groups " << owner << " and " << g;
      owner = int64_t(g);
    }
  }
  EXPECT_GT(s.groups.size(), 40u);
  // One mesh larger than a piece is still cut: a 40 x 40 grid of quads, 3200 triangles.
  Scene grid;
  grid.name = "grid";
  for (uint32_t y = 0; y <= 40; ++y)
    for (uint32_t x = 0; x <= 40; ++x)
      grid.vertices.push_back({.position = {float(x), float(y), 0.0f}, .normal = {0, 0, 1}});
  for (uint32_t y = 0; y < 40; ++y) {
    for (uint32_t x = 0; x < 40; ++x) {
      const uint32_t a = y * 41 + x, b = a + 1, c = a + 41, d = c + 1;
      for (uint32_t v : {a, b, d, a, d, c}) grid.indices.push_back(v);
    }
  }
  buildSpatialGroups(grid, 500);
  EXPECT_GE(grid.groups.size(), 7u);
  for (const DrawGroup& g : grid.groups) EXPECT_LE(g.triangleCount(), 500u);
}

TEST(SpatialGroups, OneGroupInFileOrderKeepsTheInputAsItIs) {
  Scene once = makeBuiltinScene("molecule", {.triangles = 20000, .groupSize = kOneGroupInFileOrder});
  ASSERT_EQ(once.groups.size(), 1u);
  EXPECT_EQ(once.groups[0].triangleCount(), once.triangleCount());
  EXPECT_EQ(once.groups[0].cellCount, 0u);
  EXPECT_EQ(once.groupTree.size(), 1u);
  const std::vector<uint32_t> input = once.indices;
  buildSpatialGroups(once, kOneGroupInFileOrder);  // again: nothing moves
  EXPECT_EQ(once.indices, input);
  once.validate();
}

TEST(SpatialGroups, CostCellsSplitEachGroupIntoSmallCompactCells) {
  const Scene s = makeBuiltinScene("molecule", {.triangles = 60000, .groupSize = 2000});
  uint32_t nextCell = 0;
  double cellExtent = 0, groupExtent = 0;
  for (const DrawGroup& g : s.groups) {
    ASSERT_EQ(g.firstCell, nextCell) << "cells follow group order";
    ASSERT_GE(g.cellCount, 1u);
    nextCell += g.cellCount;
    uint64_t triangles = 0;
    Aabb cover;
    for (uint32_t c = g.firstCell; c < g.firstCell + g.cellCount; ++c) {
      const CostCell& cell = s.costCells[c];
      EXPECT_LE(cell.triangles, kCostCellTriangles);
      if (g.triangleCount() > kCostCellTriangles) {
        EXPECT_GE(cell.triangles, kCostCellTriangles / 2 - 1);
      }
      triangles += cell.triangles;
      cover.extend(cell.bounds);
      cellExtent += glm::length(cell.bounds.extent());
    }
    EXPECT_EQ(triangles, g.triangleCount());
    // Together the cells hold exactly the group's vertices: the same box.
    EXPECT_EQ(cover.min, g.bounds.min);
    EXPECT_EQ(cover.max, g.bounds.max);
    groupExtent += glm::length(g.bounds.extent());
  }
  EXPECT_EQ(nextCell, s.costCells.size());
  EXPECT_LT(cellExtent / double(s.costCells.size()), 0.6 * groupExtent / double(s.groups.size()));
  Scene broken = s;
  broken.groups.back().cellCount += 1;
  EXPECT_THROW(broken.validate(), Error);
}

TEST(SceneValidation, CatchesBadIndicesNanPositionsAndBrokenGroups) {
  Scene s = makeBuiltinScene("molecule", {.triangles = 100});
  Scene badIndex = s;
  badIndex.indices[4] = static_cast<uint32_t>(badIndex.vertices.size());
  EXPECT_THROW(badIndex.validate(), Error);
  Scene nan = s;
  nan.vertices[3].position.y = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(nan.validate(), Error);
  Scene gap = s;
  gap.groups.back().indexCount -= 3;
  EXPECT_THROW(gap.validate(), Error);
  try {
    badIndex.validate();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Load);
    EXPECT_NE(std::string(e.what()).find("molecule"), std::string::npos);
  }
}

}  // namespace
}  // namespace sb

namespace sb {
namespace {

TEST(GroupTree, ChildrenCoverTheirParentAndLeavesAreTheGroups) {
  const Scene s = makeBuiltinScene("translucent", {.triangles = 60000, .groupSize = 700});
  ASSERT_FALSE(s.groupTree.empty());
  const GroupNode& root = s.groupTree[0];
  EXPECT_EQ(root.firstGroup, 0u);
  EXPECT_EQ(root.groupCount, s.groups.size());
  EXPECT_EQ(root.triangles, s.triangleCount());
  size_t leaves = 0;
  for (const GroupNode& node : s.groupTree) {
    if (node.isLeaf()) {
      ++leaves;
      ASSERT_EQ(node.groupCount, 1u);
      EXPECT_EQ(node.triangles, s.groups[node.firstGroup].triangleCount());
      continue;
    }
    const GroupNode& a = s.groupTree[static_cast<size_t>(node.children[0])];
    const GroupNode& b = s.groupTree[static_cast<size_t>(node.children[1])];
    EXPECT_EQ(a.firstGroup, node.firstGroup);
    EXPECT_EQ(b.firstGroup, a.firstGroup + a.groupCount) << "children are adjacent ranges";
    EXPECT_EQ(a.groupCount + b.groupCount, node.groupCount);
    EXPECT_EQ(a.triangles + b.triangles, node.triangles);
    for (int c = 0; c < 8; ++c) {
      EXPECT_TRUE(node.box.contains(a.box.corner(c)) && node.box.contains(b.box.corner(c)))
          << "parent box holds children";
    }
  }
  EXPECT_EQ(leaves, s.groups.size());
}

TEST(OrientedBoxes, HoldEveryVertexAndBeatAxisAlignedOnesOnTiltedData) {
  const Scene s = makeBuiltinScene("molecule", {.triangles = 40000, .groupSize = 500});
  for (const DrawGroup& g : s.groups) {
    for (uint32_t i = g.firstIndex; i < g.firstIndex + g.indexCount; ++i) {
      ASSERT_TRUE(g.box.contains(s.vertices[s.indices[i]].position));
    }
  }
  // A thin rod along the diagonal: its oriented box is far smaller than its AABB.
  std::vector<glm::vec3> rod;
  for (int i = 0; i <= 100; ++i) rod.push_back(glm::vec3(float(i)) + glm::vec3(0.01f * float(i % 3), 0, 0));
  const OrientedBox box = fitOrientedBox(rod);
  for (const glm::vec3& p : rod) EXPECT_TRUE(box.contains(p));
  EXPECT_LT(double(box.halfExtent.x) * box.halfExtent.y * box.halfExtent.z, 0.01 * 50.0 * 50.0 * 50.0);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(glm::length(box.axis[k]), 1.0f, 1e-5f);
}

}  // namespace
}  // namespace sb

namespace sb {
namespace {

// A triangle count that cannot fit is refused before anything is built, naming the
// numbers, instead of ending in std::bad_alloc.
// Sets an address-space limit 1 GB above what this (forked) process maps, asks for an
// 8192x8192 frame (3.5 GB) and exits 3 when it was refused by name.
[[noreturn]] void checkFrameUnderTightLimit() {
  std::ifstream status("/proc/self/status");
  std::string key;
  uint64_t kilobytes = 0;
  while (status >> key && key != "VmSize:") status.ignore(1 << 20, '\n');
  status >> kilobytes;
  const rlimit limit{kilobytes * 1024 + (uint64_t{1} << 30), RLIM_INFINITY};
  if (setrlimit(RLIMIT_AS, &limit) != 0) std::_Exit(4);
  try {
    checkFrameFits(8192, 8192);
  } catch (const Error& e) {
    const bool named = std::string(e.what()).find("a 8192x8192 frame's buffers need about 3.5 GB") != std::string::npos;
    std::_Exit(e.code() == ErrorCode::InvalidArgument && named ? 3 : 5);
  }
  std::_Exit(6);
}

TEST(SceneMemory, FramesThatCannotFitAreRefusedUpFront) {
  EXPECT_EQ(frameMemoryBytes(16384, 16384), uint64_t{16384} * 16384 * 52);
  EXPECT_NO_THROW(checkFrameFits(640, 480));
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(checkFrameUnderTightLimit(), ::testing::ExitedWithCode(3), "");
}

TEST(SceneMemory, ScenesThatCannotFitAreRefusedUpFront) {
  const uint64_t available = availableMemoryBytes();
  ASSERT_GT(available, 0u) << "no /proc/meminfo";
  EXPECT_NO_THROW(detail::checkSceneFits(1000, 3000, "small"));
  try {
    detail::checkSceneFits(available, available, "huge");  // at least 2 x 28 bytes per byte available
    ADD_FAILURE() << "a scene larger than memory was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::InvalidArgument);
    EXPECT_NE(std::string(e.what()).find("GB of memory available"), std::string::npos) << e.what();
  }
  if (available < uint64_t{200} << 30) {  // 4e9 triangles need about 260 GB
    EXPECT_THROW(makeBuiltinScene("molecule", {.triangles = 4000000000ULL}), Error);
  }
  MoleculeOptions tooBig{.radiusScale = 1e30f};
  EXPECT_THROW(loadMoleculeFromPdbText(
                   "ATOM      1  CA  ALA A   1       0.000   0.000   0.000  1.00  0.00           C\n", "one", tooBig),
               Error);
}

}  // namespace
}  // namespace sb

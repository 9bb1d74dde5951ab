// Distributed data (ClusterConfig::data): every rank holds only its share of the model
// (rank 0 the metadata), and every frame still equals the single render of the whole
// model bit for bit, in both depth modes; each rank's memory is its share; what cannot
// run distributed is refused on every rank.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <map>

#include "pipeline/assignments.hpp"
#include "sortboth/builtin_scenes.hpp"
#include "sortboth/cluster_renderer.hpp"
#include "sortboth/error.hpp"
#include "sortboth/model_loading.hpp"
#include "sortboth/virtual_cluster.hpp"
#include "support/cluster_shots.hpp"
#include "support/gltf_variants.hpp"
#include "support/image_expectations.hpp"
#include "support/test_scenes.hpp"
#include "support/vulkan_test.hpp"

namespace sb::test {
namespace {

// One scene per rank, each built with its own share (as a host app loads it).
std::vector<Scene> sharesOf(const std::string& name, const BuiltinSceneOptions& options, const ClusterConfig& config) {
  const int ranks = int(config.layout.forMode(config.mode).nodes()) + 1;
  std::vector<Scene> scenes;
  for (int r = 0; r < ranks; ++r) {
    BuiltinSceneOptions mine = options;
    mine.hold = [&](const Scene& metadata) { return groupsToHold(metadata, config, r, ranks); };
    scenes.push_back(makeBuiltinScene(name, mine));
  }
  return scenes;
}

// A glTF file with what the streaming loader must get right: a connected mesh of more
// triangles than one span, without normals (face normals across spans), a mesh drawn by
// several nodes, a mirroring node and a triangle strip.
GltfDocument distributableGltf() {
  GltfDocument doc;
  GltfMeshSpec grid;
  const uint32_t columns = 300, rows = 120;  // 72,000 triangles
  for (uint32_t y = 0; y <= rows; ++y)
    for (uint32_t x = 0; x <= columns; ++x)
      grid.positions.emplace_back(0.1f * float(x), 0.1f * float(y),
                                  0.4f * std::sin(0.07f * float(x)) * std::cos(0.11f * float(y)));
  for (uint32_t y = 0; y < rows; ++y)
    for (uint32_t x = 0; x < columns; ++x) {
      const uint32_t a = y * (columns + 1) + x, b = a + 1, c = a + columns + 1, d = c + 1;
      grid.indices.insert(grid.indices.end(), {a, b, d, a, d, c});
    }
  GltfMeshSpec atoms = moleculeDocument(6000).meshes[0];
  GltfMeshSpec strip;
  for (uint32_t i = 0; i < 40; ++i) strip.positions.emplace_back(0.3f * float(i / 2), 2.0f * float(i % 2), 1.5f);
  strip.mode = 5;
  doc.meshes = {grid, atoms, cubeMesh(1.5f), strip};
  doc.nodes = {{.mesh = 0},
               {.mesh = 1, .translation = {5, 6, 2}},
               {.mesh = 1, .translation = {25, 6, -2}},
               {.mesh = 2, .translation = {15, 14, 0}, .scale = {-1, 1, 1}},
               {.mesh = 3, .translation = {0, 13, 0}}};
  doc.sceneNodes = {0, 1, 2, 3, 4};
  return doc;
}

// The vertices of group g's triangles, in draw order.
std::vector<Vertex> groupTriangles(const Scene& scene, uint32_t g) {
  std::vector<Vertex> out;
  const DrawGroup& group = scene.groups[g];
  for (uint32_t i = group.firstIndex; i < group.firstIndex + group.indexCount; ++i)
    out.push_back(scene.vertices[scene.indices[i]]);
  return out;
}

bool sameVertices(const std::vector<Vertex>& a, const std::vector<Vertex>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vertex)) == 0;
}

class DistributedDataTest : public VulkanTest {
 protected:
  void expectExact(const std::string& name, const BuiltinSceneOptions& options, const ClusterConfig& config,
                   const std::string& label) {
    expectExact(makeBuiltinScene(name, options), sharesOf(name, options, config), config, label);
  }

  void expectExact(const Scene& whole, const std::vector<Scene>& shares, const ClusterConfig& config,
                   const std::string& label) {
    Renderer renderer(device(), whole);
    const int ranks = int(shares.size());
    const std::vector<ClusterFrame> frames =
        renderShots(whole, config, ranks, false, [&](int rank) -> const Scene& { return shares[size_t(rank)]; });
    ASSERT_EQ(frames.size(), kShots.size());
    for (size_t f = 0; f < frames.size(); ++f) {
      const Camera camera =
          Camera::orbit(whole.bounds, kShots[f].view, float(kShots[f].width) / float(kShots[f].height));
      EXPECT_IMAGES_EQUAL(renderer.render(camera, frameRequest(kShots[f].width, kShots[f].height)), frames[f].image,
                          label + "_" + std::to_string(f));
    }
    // Every triangle is held once per cluster, and rank 0 holds none; all know the model's size.
    EXPECT_EQ(shares[0].triangleCount(), 0u);
    for (const Scene& share : shares) EXPECT_EQ(share.modelTriangleCount(), whole.triangleCount()) << label;
    const ClusterLayout layout = config.layout.forMode(config.mode);
    for (uint32_t k = 0; k < layout.clusters(); ++k) {
      uint64_t held = 0;
      for (uint32_t j = 0; j < layout.sizes[k]; ++j) held += shares[layout.firstNode(k) + j + 1].triangleCount();
      EXPECT_EQ(held, whole.triangleCount()) << label << " cluster " << k;
    }
  }
};

TEST_F(DistributedDataTest, DepthModesMatchTheReplicatedSingleRender) {
  const BuiltinSceneOptions molecule{.triangles = 30000, .seed = 3, .groupSize = 300};
  expectExact(
      "molecule", molecule,
      {.mode = PipelineMode::SortBothDepth, .layout = ClusterLayout::parse("2x2"), .data = DataPlacement::Distributed},
      "sort_both_depth_2x2");
  expectExact("molecule", molecule,
              {.mode = PipelineMode::SortLastDepth,
               .layout = ClusterLayout::parse("1x3"),
               .schedule = "direct-send",
               .data = DataPlacement::Distributed},
              "sort_last_depth_3");
  expectExact("molecule", molecule,
              {.mode = PipelineMode::SortBothDepth,
               .layout = ClusterLayout::parse("1,2"),
               .capability = {2, 1, 3},
               .schedule = "radix-k",
               .pipelineDepth = 2,
               .data = DataPlacement::Distributed},
              "sort_both_depth_uneven_pipelined");
  // The bundled molecule tessellates only each rank's share (no whole mesh anywhere).
  expectExact("1hpv", {.triangles = 60000, .groupSize = 1000},
              {.mode = PipelineMode::SortBothDepth,
               .layout = ClusterLayout::parse("2x3"),
               .sparse = false,
               .data = DataPlacement::Distributed},
              "sort_both_depth_1hpv_2x3_dense");
}

// A glTF rank builds only its groups' vertices, streamed from the file, and they are the
// replicated load's, bit for bit: same groups, same triangles, same frames.
TEST_F(DistributedDataTest, GltfRanksBuildOnlyTheirShare) {
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "sortboth-distributed-data.glb";
  writeGltf(distributableGltf(), file, GltfContainer::Binary);
  const Scene whole = loadModel(file, {.groupSize = 2000});
  ASSERT_GT(whole.triangleCount(), 72000u);
  for (const Vertex& v : whole.vertices)
    ASSERT_NEAR(glm::length(v.normal), 1.0f, 1e-4f);  // from the faces where the file has none
  const ClusterConfig config{
      .mode = PipelineMode::SortBothDepth, .layout = ClusterLayout::parse("2x3"), .data = DataPlacement::Distributed};
  const int ranks = 7;
  std::vector<Scene> shares;
  for (int r = 0; r < ranks; ++r)
    shares.push_back(loadModel(file, {.groupSize = 2000, .hold = [&](const Scene& metadata) {
                                        return groupsToHold(metadata, config, r, ranks);
                                      }}));
  uint64_t heldVertices = 0;
  for (int r = 0; r < ranks; ++r) {
    const Scene& share = shares[size_t(r)];
    EXPECT_EQ(metadataFingerprint(share), metadataFingerprint(whole)) << "rank " << r;
    EXPECT_NO_THROW(share.validate()) << "rank " << r;
    for (uint32_t g = 0; g < share.groups.size(); ++g)
      if (share.holdsGroup(g) && r > 0) {
        EXPECT_TRUE(sameVertices(groupTriangles(share, g), groupTriangles(whole, g))) << r << " " << g;
      }
    heldVertices += share.vertices.size();
  }
  EXPECT_EQ(heldVertices, 2 * whole.vertices.size());  // each of the two clusters holds every vertex once
  expectExact(whole, shares, config, "gltf_sort_both_depth_2x3");
  std::filesystem::remove(file);
}

TEST_F(DistributedDataTest, EachRankHoldsItsShareAndTheMetadata) {
  const ClusterConfig config{
      .mode = PipelineMode::SortBothDepth, .layout = ClusterLayout::parse("2x4"), .data = DataPlacement::Distributed};
  const BuiltinSceneOptions options{.triangles = 120000, .groupSize = 1000};
  const Scene whole = makeBuiltinScene("1hpv", options);
  const std::vector<Scene> shares = sharesOf("1hpv", options, config);
  const uint64_t metadata = shares[0].memoryBytes();
  uint64_t replicatedBuffers = 0;
  {
    Renderer full(device(), whole);
    replicatedBuffers = full.sceneBufferBytes();
  }
  const std::vector<ClusterFrame> frames = renderShots(whole, config, int(shares.size()), false,
                                                       [&](int rank) -> const Scene& { return shares[size_t(rank)]; });
  ASSERT_FALSE(frames.empty());
  const FrameStats& stats = frames.back().stats;
  EXPECT_EQ(stats.clientSceneBytes, metadata);
  EXPECT_LT(metadata, whole.memoryBytes() / 10);  // boxes, counts and the tree: no triangles
  const double model = double(whole.memoryBytes() + replicatedBuffers), n = 4;
  ASSERT_EQ(stats.nodes.size(), 8u);
  for (size_t j = 0; j < stats.nodes.size(); ++j) {
    const NodeFrameStats& node = stats.nodes[j];
    EXPECT_EQ(node.sceneBytes, shares[j + 1].memoryBytes());
    EXPECT_GT(node.sceneBufferBytes, 0u);
    EXPECT_LE(double(node.sceneBytes + node.sceneBufferBytes), 1.15 * model / n + double(metadata)) << "node " << j;
    EXPECT_GT(node.peakRssBytes, 0u);
  }
}

TEST_F(DistributedDataTest, WhatCannotRunDistributedIsRefusedOnEveryRank) {
  const Scene opaque = smallMolecule("molecule", 4000);
  const Scene translucent = smallMolecule("translucent", 4000);
  const auto refusedEverywhere = [&](const Scene& scene, const ClusterConfig& config, const std::string& words) {
    const int ranks = int(config.layout.forMode(config.mode).nodes()) + 1;
    std::atomic<int> refused{0};
    runInProcess(ranks, [&](Transport& world) {
      try {
        ClusterRenderer cluster(world, scene, config);
        if (cluster.isClient())
          cluster.close();
        else
          cluster.serve();
      } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
        ++refused;
      }
    });
    EXPECT_EQ(refused, ranks) << words;
  };
  const auto distributed = [](PipelineMode mode, const char* layout) {
    return ClusterConfig{.mode = mode, .layout = ClusterLayout::parse(layout), .data = DataPlacement::Distributed};
  };
  refusedEverywhere(opaque, distributed(PipelineMode::SortBoth, "2x2"), "needs a depth mode");
  refusedEverywhere(opaque, distributed(PipelineMode::SortLast, "1x2"), "needs a depth mode");
  refusedEverywhere(opaque, distributed(PipelineMode::SortFirst, "1x2"), "sort-first");
  refusedEverywhere(translucent, distributed(PipelineMode::SortBothDepth, "1x2"), "opaque scene");
  EXPECT_THROW(parseDataPlacement("sharded"), Error);

  // One 1x2 frame where rank `odd` has its own scene: how many ranks fail, and what `odd` says.
  const auto failuresWith = [&](int odd, const Scene& oddScene, const ClusterConfig& config,
                                std::string* said = nullptr) {
    std::atomic<int> failed{0};
    runInProcess(3, [&](Transport& world) {
      try {
        ClusterRenderer cluster(world, world.rank() == odd ? oddScene : opaque, config);
        if (cluster.isClient())
          cluster.renderFrame(cameraFor(opaque, 32, 32), {.width = 32, .height = 32});
        else
          cluster.serve();
      } catch (const Error& e) {
        if (said && world.rank() == odd) *said = e.what();
        ++failed;
      }
    });
    return failed.load();
  };
  // A render rank whose scene lacks part of its share fails, and every rank hears of it.
  Scene partial = opaque;
  keepOnlyGroups(partial, {0, 1});
  EXPECT_EQ(failuresWith(2, partial, distributed(PipelineMode::SortLastDepth, "1x2")), 3);
  // Replicated data with a render rank holding only part of the model is refused.
  EXPECT_EQ(failuresWith(2, partial, {.mode = PipelineMode::SortLastDepth, .layout = ClusterLayout::parse("1x2")}), 3);
  // A render rank that loaded another model (a stale file on one node) is caught before any frame.
  const Scene other = makeBuiltinScene("molecule", {.triangles = 4000, .seed = 9, .groupSize = 300});
  std::string said;
  EXPECT_EQ(failuresWith(1, other, {.layout = ClusterLayout::parse("1x2")}, &said), 3);
  EXPECT_NE(said.find("is not rank 0's"), std::string::npos) << said;
}

TEST_F(DistributedDataTest, TheVirtualClusterSplitsByOwnerAndModelsEachNodesShare) {
  const Scene scene = smallMolecule("molecule", 30000);
  const uint32_t w = 160, h = 120;
  const Camera camera = cameraFor(scene, w, h);
  Renderer renderer(device(), scene);
  const Image expected = renderer.render(camera, frameRequest(w, h));
  const uint64_t whole = heldMemoryBytes(scene, {0, uint32_t(scene.groups.size())});
  for (const DataPlacement data : {DataPlacement::Replicated, DataPlacement::Distributed}) {
    VirtualCluster cluster(renderer, scene,
                           {.mode = PipelineMode::SortBothDepth,
                            .layout = ClusterLayout::parse("2x3"),
                            .width = w,
                            .height = h,
                            .data = data});
    const VirtualFrame frame = cluster.renderFrame(camera);
    EXPECT_IMAGES_EQUAL(expected, frame.image, std::string("virtual_") + dataPlacementName(data));
    ASSERT_EQ(frame.nodeMemoryBytes.size(), 6u);
    for (uint64_t bytes : frame.nodeMemoryBytes) {
      if (data == DataPlacement::Replicated)
        EXPECT_EQ(bytes, whole);
      else
        EXPECT_LE(double(bytes), 1.15 * double(whole) / 3);
    }
  }
  EXPECT_THROW(
      VirtualCluster(
          renderer, scene,
          {.mode = PipelineMode::SortBoth, .layout = ClusterLayout::parse("2x2"), .data = DataPlacement::Distributed}),
      Error);
}

TEST(DataPlacement, OwnersAreContiguousRunsByCapability) {
  std::vector<DrawGroup> groups(10);
  for (uint32_t g = 0; g < groups.size(); ++g) groups[g].indexCount = 3 * 100;
  const std::vector<GroupRange> runs = ownedGroupRuns(groups, {1, 1, 3});
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[0], (GroupRange{0, 2}));
  EXPECT_EQ(runs[1], (GroupRange{2, 2}));
  EXPECT_EQ(runs[2], (GroupRange{4, 6}));
  const std::vector<SlabAssignment> split = splitTileByOwner({Rect{0, 0, 4, 4}, {1, 3, 4, 9}}, runs);
  EXPECT_EQ(split[0].groups, (std::vector<uint32_t>{1}));
  EXPECT_EQ(split[1].groups, (std::vector<uint32_t>{3}));
  EXPECT_EQ(split[2].groups, (std::vector<uint32_t>{4, 9}));
  EXPECT_EQ(ownedGroupRuns(groups, {1, 1}).back(), (GroupRange{5, 5}));
  EXPECT_EQ(ownedGroupRuns({}, {1, 1}).back(), (GroupRange{0, 0}));
}

}  // namespace
}  // namespace sb::test

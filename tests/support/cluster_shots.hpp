#pragma once
// Runs an sb::ClusterRenderer over the in-process transport (one thread and one validated
// device per rank) for a fixed list of cameras and frame sizes.
#include <gtest/gtest.h>

#include <barrier>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "sortboth/cluster_renderer.hpp"
#include "sortboth/vulkan_device.hpp"
#include "support/test_scenes.hpp"
#include "support/vulkan_test.hpp"

namespace sb::test {

struct Shot {
  OrbitView view;
  uint32_t width, height;
};

// Different cameras and sizes, announced to nobody in advance.
inline const std::vector<Shot> kShots{
    {{35, 15, 0.9f}, 160, 120}, {{200, -30, 1.3f}, 97, 131}, {{80, 60, 0.7f}, 211, 64}};

// Runs body(transport, device) on ranks threads over the in-process transport, each with
// its own validated device. Validation messages fail the test. No rank uses its device
// while another makes or destroys one: the validation layer's device tables are not safe
// for that (it crashed looking up a device's functions, about 1 run in 40).
inline void runWithValidatedDevices(int ranks, const std::function<void(Transport&, VulkanDevice&)>& body) {
  std::mutex logMutex;
  std::vector<std::string> validation;
  std::barrier devicesMade(ranks), bodiesDone(ranks);
  runInProcess(ranks, [&](Transport& world) {
    ValidationLog log;
    {
      std::optional<VulkanDevice> device;
      try {
        device.emplace(VulkanDeviceOptions{.validation = true, .log = &log});
      } catch (...) {
        devicesMade.arrive_and_drop();
        bodiesDone.arrive_and_drop();
        throw;
      }
      devicesMade.arrive_and_wait();
      struct WaitForAll {
        std::barrier<>& done;
        ~WaitForAll() { done.arrive_and_wait(); }
      } waitForAll{bodiesDone};
      try {
        body(world, *device);
      } catch (const std::exception& e) {
        world.announceFailure(e.what());  // the others stop waiting on this rank and arrive too
        throw;
      }
    }
    std::lock_guard lock(logMutex);
    for (const std::string& m : log.messages()) validation.push_back(m);
  });
  for (const std::string& m : validation) ADD_FAILURE() << "Vulkan validation: " << m;
}

// Runs a ClusterRenderer on ranks threads, each with its own validated device; rank 0
// renders kShots and the frames come back in order.
// sceneOf(rank), when given, is the scene of each rank (distributed data); else all share scene.
inline std::vector<ClusterFrame> renderShots(const Scene& scene, const ClusterConfig& config, int ranks,
                                             bool overlay = false,
                                             const std::function<const Scene&(int)>& sceneOf = {}) {
  std::vector<ClusterFrame> frames;
  runWithValidatedDevices(ranks, [&](Transport& world, VulkanDevice& device) {
    ClusterRenderer cluster(world, sceneOf ? sceneOf(world.rank()) : scene, config, &device);
    if (!cluster.isClient()) return cluster.serve();
    for (const Shot& s : kShots) {
      const Camera camera = Camera::orbit(scene.bounds, s.view, float(s.width) / float(s.height));
      const FrameRequest request{.width = s.width, .height = s.height, .overlay = overlay};
      if (config.pipelineDepth == 1) {
        frames.push_back(cluster.renderFrame(camera, request));
        continue;
      }
      cluster.submitFrame(camera, request);  // pipelined: frame f+1 starts before f is collected
      if (cluster.framesInFlight() == config.pipelineDepth) frames.push_back(cluster.collectFrame());
    }
    while (cluster.framesInFlight() > 0) frames.push_back(cluster.collectFrame());
    cluster.close();
  });
  return frames;
}

}  // namespace sb::test

#pragma once
// Base fixture of every Vulkan test: a device with validation layers on, whose log must
// be empty once the device is destroyed (errors, warnings and leak reports all fail).
#include <gtest/gtest.h>

#include <optional>

#include "sortboth/vulkan_device.hpp"

namespace sb::test {

class VulkanTest : public ::testing::Test {
 protected:
  void SetUp() override { device_.emplace(VulkanDeviceOptions{.validation = true, .log = &log_}); }
  void TearDown() override {
    device_.reset();
    const auto messages = log_.messages();
    std::string all;
    for (const auto& m : messages) all += m + "\n";
    EXPECT_TRUE(messages.empty()) << "Vulkan validation reported:\n" << all;
  }
  VulkanDevice& device() { return *device_; }
  ValidationLog& log() { return log_; }

 private:
  ValidationLog log_;  // declared first: outlives the device and sees its destruction
  std::optional<VulkanDevice> device_;
};

}  // namespace sb::test

// The validation plumbing itself: without this, "no validation errors" could be a
// messenger that never fires.
#include <gtest/gtest.h>
#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif

#include "sortboth/vulkan_device.hpp"
#include "vk/vulkan_device_impl.hpp"

namespace sb {
namespace {

TEST(Validation, TheLogCatchesAnInvalidCall) {
  ValidationLog log;
  {
    VulkanDevice device({.validation = true, .log = &log});
    ASSERT_TRUE(device.validationEnabled());
    // A zero-sized buffer violates VUID-VkBufferCreateInfo-size-00912.
    const VkBufferCreateInfo info{.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO,
                                  .size = 0,
                                  .usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                  .sharingMode = VK_SHARING_MODE_EXCLUSIVE};
    VkBuffer buffer = VK_NULL_HANDLE;
    const auto& vkd = device.impl().device;
    if (vkd.getDispatcher()->vkCreateBuffer(*vkd, &info, nullptr, &buffer) == VK_SUCCESS) {
      vkd.getDispatcher()->vkDestroyBuffer(*vkd, buffer, nullptr);
    }
  }
  EXPECT_GT(log.issueCount(), 0u);
  bool mentionsSize = false;
  for (const auto& m : log.messages()) mentionsSize = mentionsSize || m.find("00912") != std::string::npos;
  EXPECT_TRUE(mentionsSize);
}

TEST(Validation, TheLogCatchesALeak) {
  ValidationLog log;
  {
    VulkanDevice device({.validation = true, .log = &log});
    const auto& vkd = device.impl().device;
    const VkBufferCreateInfo info{.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO,
                                  .size = 64,
                                  .usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                  .sharingMode = VK_SHARING_MODE_EXCLUSIVE};
    VkBuffer leaked = VK_NULL_HANDLE;
#if defined(__SANITIZE_ADDRESS__)
    const __lsan::ScopedDisabler leakOnPurpose;  // this leak is the point: not LeakSanitizer's to report
#endif
    ASSERT_EQ(vkd.getDispatcher()->vkCreateBuffer(*vkd, &info, nullptr, &leaked), VK_SUCCESS);
  }  // the device is destroyed with the buffer still alive: the layer must report it
  EXPECT_GT(log.issueCount(), 0u);
}

TEST(DeviceChoice, DefaultIsLavapipeAndBadSelectorsAreClearErrors) {
  VulkanDevice device({.validation = false, .device = std::string("")});
  EXPECT_NE(device.deviceName().find("llvmpipe"), std::string::npos);
  try {
    VulkanDevice missing({.validation = false, .device = std::string("no-such-gpu")});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::Vulkan);
    EXPECT_NE(std::string(e.what()).find("llvmpipe"), std::string::npos) << "the message lists the devices";
  }
  EXPECT_THROW(VulkanDevice({.validation = false, .device = std::string("99")}), Error);
  EXPECT_NO_THROW(VulkanDevice({.validation = false, .device = std::string("0")}));
}

}  // namespace
}  // namespace sb

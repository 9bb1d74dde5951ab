#include "sortboth/vulkan_device.hpp"

namespace sb {

void ValidationLog::record(bool isError, const std::string& message) {
  std::lock_guard lock(mutex_);
  messages_.push_back((isError ? "error: " : "warning: ") + message);
}

std::vector<std::string> ValidationLog::messages() const {
  std::lock_guard lock(mutex_);
  return messages_;
}

size_t ValidationLog::issueCount() const {
  std::lock_guard lock(mutex_);
  return messages_.size();
}

}  // namespace sb

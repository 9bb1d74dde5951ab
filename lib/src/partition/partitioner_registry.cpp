// The one table of partitioning algorithms: name, factory and capabilities.
#include <algorithm>
#include <string>

#include "sortboth/error.hpp"
#include "sortboth/partition.hpp"

namespace sb {
namespace detail {
std::unique_ptr<Partitioner> makeDpbpPartitioner();
std::unique_ptr<Partitioner> makeStaticPartitioner();
std::unique_ptr<Partitioner> makeInterleavedPartitioner();
std::unique_ptr<Partitioner> makeMedianCutPartitioner();
std::unique_ptr<Partitioner> makeMahdPartitioner();
std::unique_ptr<Partitioner> makeDpbpGpuPartitioner(VulkanDevice& device);
}  // namespace detail

namespace {

struct Entry {
  PartitionerInfo info;
  std::unique_ptr<Partitioner> (*make)(VulkanDevice*);
};

const std::vector<Entry>& entries() {
  static const std::vector<Entry> table{
      {{"dpbp", {.warmStart = true}}, [](VulkanDevice*) { return detail::makeDpbpPartitioner(); }},
      {{"dpbp-gpu", {.warmStart = true, .needsDevice = true}},
       [](VulkanDevice* device) { return detail::makeDpbpGpuPartitioner(*device); }},
      {{"static", {}}, [](VulkanDevice*) { return detail::makeStaticPartitioner(); }},
      {{"interleaved", {.oneRectPerNode = false}}, [](VulkanDevice*) { return detail::makeInterleavedPartitioner(); }},
      {{"median-cut", {}}, [](VulkanDevice*) { return detail::makeMedianCutPartitioner(); }},
      {{"mahd", {}}, [](VulkanDevice*) { return detail::makeMahdPartitioner(); }},
  };
  return table;
}

const Entry* find(const std::string& name) {
  for (const Entry& e : entries())
    if (e.info.name == name) return &e;
  return nullptr;
}

}  // namespace

const std::vector<PartitionerInfo>& partitionerRegistry() {
  static const std::vector<PartitionerInfo> infos = [] {
    std::vector<PartitionerInfo> out;
    for (const Entry& e : entries()) out.push_back(e.info);
    return out;
  }();
  return infos;
}

std::vector<std::string> partitionerNames() {
  std::vector<std::string> names;
  for (const Entry& e : entries()) names.push_back(e.info.name);
  return names;
}

PartitionerCapabilities Partitioner::capabilities() const {
  const Entry* e = find(name());
  return e ? e->info.capabilities : PartitionerCapabilities{};
}

std::unique_ptr<Partitioner> makePartitioner(const std::string& name, VulkanDevice* device) {
  const Entry* e = find(name);
  if (!e) {
    std::string known;
    for (const std::string& n : partitionerNames()) known += (known.empty() ? "" : ", ") + n;
    throw Error(ErrorCode::InvalidArgument, "unknown partitioner '" + name + "' (known: " + known + ")");
  }
  if (e->info.capabilities.needsDevice && !device)
    throw Error(ErrorCode::InvalidArgument, name + " needs a Vulkan device");
  return e->make(device);
}

}  // namespace sb

// Memory estimates checked before work starts. The scene's: vertices and indices as
// stored, with groups and cost cells (about 2 bytes per index), plus the renderer's
// device buffers (vertices, indices and the culled index copy). The frame's: see
// frameMemoryBytes.
#include "scene/memory_budget.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include "sortboth/error.hpp"
#include "sortboth/memory_budget.hpp"
#include "sortboth/scene.hpp"

namespace sb {
namespace {

// The value of a "Key:   value kB" line of a /proc file, in bytes.
std::optional<uint64_t> procKilobytes(const char* file, const std::string& key) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key, 0) != 0) continue;
    std::istringstream fields(line.substr(key.size()));
    uint64_t kilobytes = 0;
    if (fields >> kilobytes) return kilobytes * 1024;
  }
  return std::nullopt;
}

std::optional<uint64_t> readNumber(const std::string& file) {
  std::ifstream in(file);
  uint64_t value = 0;
  if (in >> value) return value;
  return std::nullopt;  // missing, or "max"
}

// Headroom under the cgroup v2 limit of this process, when it has one.
std::optional<uint64_t> cgroupHeadroom() {
  std::ifstream self("/proc/self/cgroup");
  std::string line, path;
  while (std::getline(self, line))
    if (line.rfind("0::", 0) == 0) path = line.substr(3);
  for (const std::string& dir : {"/sys/fs/cgroup" + path, std::string("/sys/fs/cgroup")}) {
    const auto limit = readNumber(dir + "/memory.max");
    if (!limit) continue;
    const uint64_t used = readNumber(dir + "/memory.current").value_or(0);
    return *limit > used ? *limit - used : 0;
  }
  return std::nullopt;
}

// Headroom under RLIMIT_AS (ulimit -v), when it is set.
std::optional<uint64_t> addressSpaceHeadroom() {
  rlimit limit{};
  if (getrlimit(RLIMIT_AS, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return std::nullopt;
  const uint64_t mapped = procKilobytes("/proc/self/status", "VmSize:").value_or(0);
  return limit.rlim_cur > mapped ? uint64_t(limit.rlim_cur) - mapped : 0;
}

[[noreturn]] void refuse(const std::string& what, double bytes, uint64_t available) {
  char text[320];
  std::snprintf(text, sizeof text, "%s need about %.1f GB, more than the %.1f GB of memory available", what.c_str(),
                bytes / 1e9, double(available) / 1e9);
  throw Error(ErrorCode::InvalidArgument, text);
}

}  // namespace

uint64_t availableMemoryBytes() {
  std::optional<uint64_t> available;  // a limit with no headroom left is 0, not "unknown"
  for (const auto& limit :
       {procKilobytes("/proc/meminfo", "MemAvailable:"), cgroupHeadroom(), addressSpaceHeadroom()}) {
    if (limit) available = std::min(available.value_or(*limit), *limit);
  }
  return available.value_or(0);
}

// getrusage, not /proc/self/status: it is read every frame on every rank, and this is one
// system call where the file is a read and a parse. ru_maxrss is VmHWM, in KiB.
uint64_t peakResidentBytes() {
  rusage usage{};
  return getrusage(RUSAGE_SELF, &usage) == 0 ? uint64_t(usage.ru_maxrss) * 1024 : 0;
}

uint64_t frameMemoryBytes(uint32_t width, uint32_t height) {
  // Per pixel: RGBA16F colour + 32-bit depth on the device (12), their readback copies
  // (12), the host image (12) and the EXR writer's RGBA float copy (16).
  constexpr uint64_t kBytesPerPixel = 12 + 12 + 12 + 16;
  return uint64_t{width} * height * kBytesPerPixel;
}

void checkFrameFits(uint32_t width, uint32_t height) {
  const uint64_t bytes = frameMemoryBytes(width, height);
  const uint64_t available = availableMemoryBytes();
  if (available == 0 || bytes <= available) return;
  refuse("a " + std::to_string(width) + "x" + std::to_string(height) + " frame's buffers", double(bytes), available);
}

namespace detail {

void checkSceneFits(uint64_t vertices, uint64_t indices, const std::string& what) {
  const double host = double(vertices) * sizeof(Vertex) + double(indices) * (sizeof(uint32_t) + 2);
  const double device = double(vertices) * sizeof(Vertex) + double(indices) * 2 * sizeof(uint32_t);
  const double bytes = host + device;
  const uint64_t available = availableMemoryBytes();
  if (available == 0 || bytes <= double(available)) return;
  refuse(what + ": " + std::to_string(indices / 3) + " triangles", bytes, available);
}

}  // namespace detail
}  // namespace sb

// The scene memory estimate: vertices and indices as stored, cost cells and groups (a few
// bytes per triangle), times two for the device buffers the renderer uploads.
#include "scene/memory_budget.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>

#include "sortboth/error.hpp"
#include "sortboth/scene.hpp"

namespace sb::detail {

uint64_t availableMemoryBytes() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  uint64_t kilobytes = 0;
  std::string unit;
  while (meminfo >> key >> kilobytes >> unit)
    if (key == "MemAvailable:") return kilobytes * 1024;
  return 0;
}

void checkSceneFits(uint64_t vertices, uint64_t indices, const std::string& what) {
  const double bytes = 2.0 * (double(vertices) * sizeof(Vertex) + double(indices) * (sizeof(uint32_t) + 2));
  const uint64_t available = availableMemoryBytes();
  if (available == 0 || bytes <= double(available)) return;
  char text[256];
  std::snprintf(text, sizeof text, "%s: %llu triangles need about %.1f GB, more than the %.1f GB of memory available", what.c_str(),
                static_cast<unsigned long long>(indices / 3), bytes / 1e9, double(available) / 1e9);
  throw Error(ErrorCode::InvalidArgument, text);
}

}  // namespace sb::detail

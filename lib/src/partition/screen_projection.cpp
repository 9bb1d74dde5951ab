// Units (draw groups or coarser tree nodes) to clipped pixel intervals: the one
// definition every partitioner, CPU or GPU, consumes.
#include <algorithm>
#include <cmath>

#include "partition/screen_projection.hpp"
#include "sortboth/partition.hpp"

namespace sb {
namespace detail {

std::optional<ScreenInterval> projectUnit(const Scene& scene, uint32_t unit, const glm::mat4& viewProjection, uint32_t width,
                                          uint32_t height, double k) {
  const GroupNode& node = scene.groupTree[unit];
  float minX = std::numeric_limits<float>::max(), maxX = std::numeric_limits<float>::lowest();
  float minY = minX, maxY = maxX, minZ = minX, maxZ = maxX;
  bool crossesEyePlane = false;
  int behind = 0;
  for (int i = 0; i < 8; ++i) {
    const glm::vec4 clip = viewProjection * glm::vec4(node.box.corner(i), 1.0f);
    if (clip.w <= 1e-6f) {
      crossesEyePlane = true;
      ++behind;
      continue;
    }
    const glm::vec3 ndc = glm::vec3(clip) / clip.w;
    minX = std::min(minX, ndc.x), maxX = std::max(maxX, ndc.x);
    minY = std::min(minY, ndc.y), maxY = std::max(maxY, ndc.y);
    minZ = std::min(minZ, ndc.z), maxZ = std::max(maxZ, ndc.z);
  }
  if (behind == 8) return std::nullopt;  // entirely behind the eye
  ScreenInterval s{unit, 0, width - 1, 0, height - 1, 0};
  if (!crossesEyePlane) {
    if (maxZ < 0.0f || minZ > 1.0f) return std::nullopt;  // entirely before near or beyond far
    const auto w = static_cast<float>(width), h = static_cast<float>(height);
    const float x0 = (minX * 0.5f + 0.5f) * w, x1 = (maxX * 0.5f + 0.5f) * w;
    const float y0 = (minY * 0.5f + 0.5f) * h, y1 = (maxY * 0.5f + 0.5f) * h;
    if (x1 <= 0.0f || y1 <= 0.0f || x0 >= w || y0 >= h) return std::nullopt;
    // Columns whose area the box touches, one pixel of margin for rasterizer rounding.
    s.x0 = static_cast<uint32_t>(std::clamp(std::floor(x0) - 1.0f, 0.0f, w - 1.0f));
    s.x1 = static_cast<uint32_t>(std::clamp(std::ceil(x1), 0.0f, w - 1.0f));
    s.y0 = static_cast<uint32_t>(std::clamp(std::floor(y0) - 1.0f, 0.0f, h - 1.0f));
    s.y1 = static_cast<uint32_t>(std::clamp(std::ceil(y1), 0.0f, h - 1.0f));
  }
  const double pixels = double(s.x1 - s.x0 + 1) * double(s.y1 - s.y0 + 1);
  const double weight = static_cast<double>(node.triangles) + std::round(k * pixels);
  s.weight = static_cast<uint32_t>(std::min(weight, double(UINT32_MAX / 64)));  // sums stay in 32 bits on the GPU
  return s;
}

std::vector<uint32_t> selectUnits(const Scene& scene, uint32_t coarseLevels) {
  std::vector<uint32_t> heights(scene.groupTree.size(), 0);
  for (size_t i = scene.groupTree.size(); i-- > 0;) {  // children come after parents
    const GroupNode& n = scene.groupTree[i];
    if (!n.isLeaf()) heights[i] = 1 + std::max(heights[static_cast<size_t>(n.children[0])], heights[static_cast<size_t>(n.children[1])]);
  }
  std::vector<uint32_t> units;
  std::vector<uint32_t> stack;
  if (!scene.groupTree.empty()) stack.push_back(0);
  while (!stack.empty()) {
    const uint32_t n = stack.back();
    stack.pop_back();
    const GroupNode& node = scene.groupTree[n];
    if (node.isLeaf() || heights[n] <= coarseLevels) {
      units.push_back(n);
    } else {
      stack.push_back(static_cast<uint32_t>(node.children[1]));
      stack.push_back(static_cast<uint32_t>(node.children[0]));
    }
  }
  std::sort(units.begin(), units.end(), [&](uint32_t a, uint32_t b) {
    return scene.groupTree[a].firstGroup < scene.groupTree[b].firstGroup;
  });
  return units;
}

}  // namespace detail

std::vector<ScreenInterval> projectUnits(const Scene& scene, const Camera& camera, uint32_t width, uint32_t height,
                                         const PartitionOptions& options) {
  const glm::mat4 viewProjection = camera.viewProjection();
  std::vector<ScreenInterval> intervals;
  for (uint32_t unit : detail::selectUnits(scene, options.coarseLevels)) {
    if (auto s = detail::projectUnit(scene, unit, viewProjection, width, height, options.cost.k)) intervals.push_back(*s);
  }
  return intervals;
}

}  // namespace sb

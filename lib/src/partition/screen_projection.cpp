// Units (draw groups or coarser tree nodes) to clipped pixel intervals: the one
// definition every partitioner, CPU or GPU, consumes.
#include <algorithm>
#include <cmath>
#include <limits>

#include "partition/screen_projection.hpp"
#include "sortboth/partition.hpp"

namespace sb {
namespace detail {

namespace {

// The clipped pixel interval of a box given by its eight corners in clip space (weight
// left 0), or nothing when it is off-screen.
template <class ClipCorner>
std::optional<ScreenInterval> projectClipBox(ClipCorner clipCorner, uint32_t unit, uint32_t width, uint32_t height) {
  float x[8], y[8], z[8], w[8];
  for (int i = 0; i < 8; ++i) {
    const glm::vec4 clip = clipCorner(i);
    x[i] = clip.x;
    y[i] = clip.y;
    z[i] = clip.z;
    w[i] = clip.w;
  }
  float minX = std::numeric_limits<float>::max(), maxX = std::numeric_limits<float>::lowest();
  float minY = minX, maxY = maxX, minZ = minX, maxZ = maxX;
  int behind = 0;
  for (int i = 0; i < 8; ++i) behind += w[i] <= 1e-6f ? 1 : 0;
  const bool crossesEyePlane = behind > 0;
  if (!crossesEyePlane) {
    // The common case without branches, so that the compiler can vectorise it.
    for (int i = 0; i < 8; ++i) {
      const float inverse = 1.0f / w[i];
      const float nx = x[i] * inverse, ny = y[i] * inverse, nz = z[i] * inverse;
      minX = std::min(minX, nx);
      maxX = std::max(maxX, nx);
      minY = std::min(minY, ny);
      maxY = std::max(maxY, ny);
      minZ = std::min(minZ, nz);
      maxZ = std::max(maxZ, nz);
    }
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
  return s;
}

// triangles + k * pixels of the interval, saturated so that sums stay in 32 bits on the GPU.
uint32_t intervalWeight(const ScreenInterval& s, uint64_t triangles, double k) {
  const double pixels = double(s.x1 - s.x0 + 1) * double(s.y1 - s.y0 + 1);
  const double weight = static_cast<double>(triangles) + std::round(k * pixels);
  return static_cast<uint32_t>(std::min(weight, double(UINT32_MAX / 64)));
}

}  // namespace

std::optional<ScreenInterval> projectUnit(const Scene& scene, uint32_t unit, const glm::mat4& viewProjection,
                                          uint32_t width, uint32_t height, double k) {
  const GroupNode& node = scene.groupTree[unit];
  auto s =
      projectClipBox([&](int c) { return viewProjection * glm::vec4(node.box.corner(c), 1.0f); }, unit, width, height);
  if (s) s->weight = intervalWeight(*s, node.triangles, k);
  return s;
}

void projectCostCells(const Scene& scene, uint32_t unit, const glm::mat4& viewProjection, uint32_t width,
                      uint32_t height, double k, std::vector<ScreenInterval>& out, std::vector<uint32_t>* cells) {
  const DrawGroup& group = scene.groups[scene.groupTree[unit].firstGroup];
  for (uint32_t c = group.firstCell; c < group.firstCell + group.cellCount; ++c) {
    const CostCell& cell = scene.costCells[c];
    // Corners in clip space from one transformed corner plus the three scaled edges: the
    // client projects every cell of the frame, so 4 matrix products instead of 8.
    const glm::vec4 base = viewProjection * glm::vec4(cell.bounds.min, 1.0f);
    const glm::vec3 size = cell.bounds.max - cell.bounds.min;
    const glm::vec4 ex = viewProjection[0] * size.x, ey = viewProjection[1] * size.y, ez = viewProjection[2] * size.z;
    auto s = projectClipBox(
        [&](int i) {
          return base + (i & 1 ? ex : glm::vec4(0)) + (i & 2 ? ey : glm::vec4(0)) + (i & 4 ? ez : glm::vec4(0));
        },
        unit, width, height);
    if (!s) continue;
    s->weight = intervalWeight(*s, cell.triangles, k);
    out.push_back(*s);
    if (cells) cells->push_back(c);
  }
}

bool hasCostCells(const Scene& scene, uint32_t unit) {
  const GroupNode& node = scene.groupTree[unit];
  return node.isLeaf() && scene.groups[node.firstGroup].cellCount > 0;
}

std::vector<uint32_t> selectUnits(const Scene& scene, uint32_t coarseLevels) {
  std::vector<uint32_t> heights(scene.groupTree.size(), 0);
  for (size_t i = scene.groupTree.size(); i-- > 0;) {  // children come after parents
    const GroupNode& n = scene.groupTree[i];
    if (!n.isLeaf())
      heights[i] =
          1 + std::max(heights[static_cast<size_t>(n.children[0])], heights[static_cast<size_t>(n.children[1])]);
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
  std::sort(units.begin(), units.end(),
            [&](uint32_t a, uint32_t b) { return scene.groupTree[a].firstGroup < scene.groupTree[b].firstGroup; });
  return units;
}

}  // namespace detail

std::vector<ScreenInterval> projectUnits(const Scene& scene, const Camera& camera, uint32_t width, uint32_t height,
                                         const PartitionOptions& options) {
  const glm::mat4 viewProjection = camera.viewProjection();
  std::vector<ScreenInterval> intervals;
  for (uint32_t unit : detail::selectUnits(scene, options.coarseLevels)) {
    if (options.costCells && detail::hasCostCells(scene, unit)) {
      detail::projectCostCells(scene, unit, viewProjection, width, height, options.cost.k, intervals);
    } else if (auto s = detail::projectUnit(scene, unit, viewProjection, width, height, options.cost.k)) {
      intervals.push_back(*s);
    }
  }
  return intervals;
}

}  // namespace sb

#include "render/group_culling.hpp"

#include <algorithm>
#include <string>

#include "sortboth/error.hpp"

namespace sb::detail {
namespace {

bool reaches(const OrientedBox& box, const CullRegion& r) {
  float minX = std::numeric_limits<float>::max(), maxX = std::numeric_limits<float>::lowest();
  float minY = minX, maxY = maxX, minZ = minX, maxZ = maxX;
  for (int i = 0; i < 8; ++i) {
    const glm::vec4 clip = r.viewProjection * glm::vec4(box.corner(i), 1.0f);
    if (clip.w <= 1e-6f) return true;  // crosses the eye plane: do not guess
    const glm::vec3 ndc = glm::vec3(clip) / clip.w;
    minX = std::min(minX, ndc.x);
    maxX = std::max(maxX, ndc.x);
    minY = std::min(minY, ndc.y);
    maxY = std::max(maxY, ndc.y);
    minZ = std::min(minZ, ndc.z);
    maxZ = std::max(maxZ, ndc.z);
  }
  const auto w = static_cast<float>(r.frameWidth), h = static_cast<float>(r.frameHeight);
  const float x0 = (minX * 0.5f + 0.5f) * w - kCullPixelMargin, x1 = (maxX * 0.5f + 0.5f) * w + kCullPixelMargin;
  const float y0 = (minY * 0.5f + 0.5f) * h - kCullPixelMargin, y1 = (maxY * 0.5f + 0.5f) * h + kCullPixelMargin;
  if (x1 < static_cast<float>(r.tile.x) || x0 > static_cast<float>(r.tile.x + r.tile.width)) return false;
  if (y1 < static_cast<float>(r.tile.y) || y0 > static_cast<float>(r.tile.y + r.tile.height)) return false;
  if (maxZ < -kCullDepthMargin || minZ > 1.0f + kCullDepthMargin) return false;  // outside near/far
  if (maxZ + kCullDepthMargin < r.slab.front || minZ - kCullDepthMargin >= r.slab.back) return false;
  return true;
}

void append(std::vector<DrawRange>& ranges, const DrawGroup& g, bool merge) {
  if (merge && !ranges.empty() && ranges.back().firstIndex + ranges.back().indexCount == g.firstIndex) {
    ranges.back().indexCount += g.indexCount;
  } else {
    ranges.push_back({g.firstIndex, g.indexCount});
  }
}

}  // namespace

DrawList buildDrawList(const std::vector<DrawGroup>& groups, const std::optional<std::vector<uint32_t>>& ids,
                       const CullRegion& region) {
  std::vector<uint32_t> chosen;
  if (ids) {
    chosen = *ids;
    for (uint32_t id : chosen) {
      if (id >= groups.size()) {
        throw Error(ErrorCode::InvalidArgument, "group id " + std::to_string(id) + " does not exist (scene has " +
                                                    std::to_string(groups.size()) + " groups)");
      }
    }
    // Scene order makes depth ties resolve exactly as in the full render.
    std::sort(chosen.begin(), chosen.end());
    chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());
  } else {
    chosen.resize(groups.size());
    for (uint32_t i = 0; i < chosen.size(); ++i) chosen[i] = i;
  }

  DrawList list;
  std::vector<std::pair<float, uint32_t>> translucent;  // (eye distance of centre, id)
  for (uint32_t id : chosen) {
    const DrawGroup& g = groups[id];
    if (g.indexCount == 0 || !reaches(g.box, region)) continue;
    ++list.groups;
    list.triangles += g.triangleCount();
    if (g.translucent) {
      translucent.emplace_back(-(region.view * glm::vec4(g.bounds.center(), 1.0f)).z, id);
    } else {
      append(list.opaque, g, true);
    }
  }
  // Back to front; equal distances in id order so every node sorts identically.
  std::sort(translucent.begin(), translucent.end(), [](const auto& a, const auto& b) {
    return a.first > b.first || (a.first == b.first && a.second < b.second);
  });
  for (const auto& [distance, id] : translucent) append(list.translucent, groups[id], false);
  return list;
}

}  // namespace sb::detail

#include "render/triangle_culling.hpp"

#include <algorithm>
#include <limits>

namespace sb::detail {
namespace {

// A draw call costs lavapipe more than the slab test saves on a short stretch: only this
// many consecutive inside triangles are drawn without the test (a draw per short run is
// slower than never skipping the test; the value is not sensitive within a factor of 4).
constexpr uint32_t kMinInsideTriangles = 2048;

// Appends a range that follows the last one in the compacted buffer; neighbours with the
// same test join (one draw keeps their order).
void appendRange(std::vector<DrawRange>& ranges, DrawRange r) {
  if (!ranges.empty() && ranges.back().slabTest == r.slabTest) {
    ranges.back().indexCount += r.indexCount;
  } else {
    ranges.push_back(r);
  }
}

// Inside stretches shorter than kMinInsideTriangles take the slab test after all.
void settleSlabTests(std::vector<DrawRange>& ranges) {
  std::vector<DrawRange> settled;
  for (DrawRange r : ranges) {
    r.slabTest = r.slabTest || r.indexCount < 3 * kMinInsideTriangles;
    appendRange(settled, r);
  }
  ranges = std::move(settled);
}

}  // namespace

TriangleCuller::TriangleCuller(const std::vector<Vertex>& vertices, const std::vector<uint32_t>& indices,
                               const std::vector<DrawGroup>& groups, std::span<const uint32_t> source) {
  if (source.size() >= indices.size()) {
    indices_ = source;
  } else {
    ownIndices_ = indices;
    indices_ = ownIndices_;
  }
  // A run ends after kRunTriangles or where the next triangle does not touch its box
  // (input order jumps elsewhere, e.g. to the next atom of a molecule).
  for (const DrawGroup& g : groups) {
    Run run{g.firstIndex, 0, {}};
    for (uint32_t t = g.firstIndex; t < g.firstIndex + g.indexCount; t += 3) {
      Aabb triangle;
      for (uint32_t i = t; i < t + 3; ++i) triangle.extend(vertices[indices[i]].position);
      const bool touches = run.indexCount == 0 || (glm::all(glm::lessThanEqual(triangle.min, run.box.max)) &&
                                                   glm::all(glm::greaterThanEqual(triangle.max, run.box.min)));
      if (run.indexCount == 3 * kRunTriangles || !touches) {
        runs_.push_back(run);
        run = Run{t, 0, {}};
      }
      run.indexCount += 3;
      run.box.extend(triangle);
    }
    if (run.indexCount > 0) runs_.push_back(run);
  }
}

bool TriangleCuller::worthIt(const CullRegion& r) {
  return r.slab.limited() || uint64_t{r.tile.width} * r.tile.height < uint64_t{r.frameWidth} * r.frameHeight;
}

DrawList TriangleCuller::compact(const DrawList& draws, const CullRegion& r, uint32_t* out) const {
  const glm::mat4& m = r.viewProjection;
  const glm::vec4 rowX(m[0][0], m[1][0], m[2][0], m[3][0]), rowY(m[0][1], m[1][1], m[2][1], m[3][1]);
  const glm::vec4 rowZ(m[0][2], m[1][2], m[2][2], m[3][2]), rowW(m[0][3], m[1][3], m[2][3], m[3][3]);
  const auto w = static_cast<float>(r.frameWidth), h = static_cast<float>(r.frameHeight);
  // The region in NDC, widened by the margins.
  const float x0 = (float(r.tile.x) - kCullPixelMargin) / w * 2 - 1,
              x1 = (float(r.tile.x + r.tile.width) + kCullPixelMargin) / w * 2 - 1;
  const float y0 = (float(r.tile.y) - kCullPixelMargin) / h * 2 - 1,
              y1 = (float(r.tile.y + r.tile.height) + kCullPixelMargin) / h * 2 - 1;
  const float z0 = std::max(r.slab.front, 0.0f) - kCullDepthMargin, z1 = std::min(r.slab.back, 1.0f) + kCullDepthMargin;

  DrawList result;
  result.groups = draws.groups;
  uint32_t written = 0;
  // Window depths that are wholly inside the slab, narrowed by the margin.
  const float inner0 = r.slab.front + kCullDepthMargin, inner1 = r.slab.back - kCullDepthMargin;
  struct Reach {
    bool reaches, inside;
  };
  auto reach = [&](const Aabb& box) -> Reach {
    float lo[3] = {std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
                   std::numeric_limits<float>::max()};
    float hi[3] = {std::numeric_limits<float>::lowest(), std::numeric_limits<float>::lowest(),
                   std::numeric_limits<float>::lowest()};
    for (int c = 0; c < 8; ++c) {
      const glm::vec4 p(c & 1 ? box.max.x : box.min.x, c & 2 ? box.max.y : box.min.y, c & 4 ? box.max.z : box.min.z,
                        1.0f);
      const float cw = glm::dot(rowW, p);
      if (cw <= 1e-6f) return {true, false};  // reaches behind the eye: let the clipper decide
      const float inv = 1.0f / cw;
      const float ndc[3] = {glm::dot(rowX, p) * inv, glm::dot(rowY, p) * inv, glm::dot(rowZ, p) * inv};
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], ndc[a]);
        hi[a] = std::max(hi[a], ndc[a]);
      }
    }
    return {hi[0] >= x0 && lo[0] <= x1 && hi[1] >= y0 && lo[1] <= y1 && hi[2] >= z0 && lo[2] < z1,
            lo[2] >= inner0 && hi[2] < inner1};
  };
  // Kept runs are written one after another, so consecutive draws of one list always abut:
  // opaque runs and translucent groups (already back to front) keep their order.
  auto compactRanges = [&](const std::vector<DrawRange>& in, std::vector<DrawRange>& to) {
    for (const DrawRange& range : in) {
      const uint32_t start = written;
      // The runs of this range (ranges start and end on group, hence run, boundaries).
      auto run = std::lower_bound(runs_.begin(), runs_.end(), range.firstIndex,
                                  [](const Run& candidate, uint32_t index) { return candidate.firstIndex < index; });
      for (; run != runs_.end() && run->firstIndex < range.firstIndex + range.indexCount; ++run) {
        const Reach reached = reach(run->box);
        if (!reached.reaches) continue;
        appendRange(to, {written, run->indexCount, r.slab.limited() && !reached.inside});
        std::copy_n(indices_.begin() + run->firstIndex, run->indexCount, out + written);
        written += run->indexCount;
      }
      result.triangles += (written - start) / 3;
    }
  };
  compactRanges(draws.opaque, result.opaque);
  compactRanges(draws.translucent, result.translucent);
  if (r.slab.limited()) {
    settleSlabTests(result.opaque);
    settleSlabTests(result.translucent);
  }
  return result;
}

}  // namespace sb::detail

#include "scene/icosphere.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace sb::detail {

UnitSphere makeIcosphere(uint32_t level) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  UnitSphere s;
  for (const glm::vec3& v : {glm::vec3(-1, t, 0), glm::vec3(1, t, 0), glm::vec3(-1, -t, 0), glm::vec3(1, -t, 0),
                             glm::vec3(0, -1, t), glm::vec3(0, 1, t), glm::vec3(0, -1, -t), glm::vec3(0, 1, -t),
                             glm::vec3(t, 0, -1), glm::vec3(t, 0, 1), glm::vec3(-t, 0, -1), glm::vec3(-t, 0, 1)}) {
    s.vertices.push_back(glm::normalize(v));
  }
  s.indices = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4,  11, 10, 2,  10, 7, 6, 7, 1, 8,
               3, 9,  4, 3, 4, 2, 3, 2, 6, 3, 6, 8,  3, 8,  9,  4, 9, 5, 2, 4,  11, 6,  2,  10, 8,  6, 7, 9, 8, 1};
  for (uint32_t l = 0; l < level; ++l) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> midpoints;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      const auto key = std::minmax(a, b);
      auto [it, inserted] = midpoints.try_emplace({key.first, key.second}, 0u);
      if (inserted) {
        it->second = static_cast<uint32_t>(s.vertices.size());
        s.vertices.push_back(glm::normalize(s.vertices[a] + s.vertices[b]));
      }
      return it->second;
    };
    std::vector<uint32_t> next;
    next.reserve(s.indices.size() * 4);
    for (size_t i = 0; i < s.indices.size(); i += 3) {
      const uint32_t a = s.indices[i], b = s.indices[i + 1], c = s.indices[i + 2];
      const uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      next.insert(next.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
    }
    s.indices = std::move(next);
  }
  return s;
}

}  // namespace sb::detail

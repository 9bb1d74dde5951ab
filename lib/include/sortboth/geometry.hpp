#pragma once
// Small value types shared by scene, camera, renderer and partitioners.
#include <cstdint>
#include <glm/glm.hpp>
#include <limits>

namespace sb {

/// An integer pixel rectangle: columns [x, x + width), rows [y, y + height); row 0 is the top.
struct Rect {
  uint32_t x = 0;
  uint32_t y = 0;
  uint32_t width = 0;
  uint32_t height = 0;

  /// True when the rectangle holds no pixel.
  bool empty() const { return width == 0 || height == 0; }
  /// True when the rectangle lies inside a frame of frameWidth x frameHeight.
  bool fitsIn(uint32_t frameWidth, uint32_t frameHeight) const {
    return uint64_t{x} + width <= frameWidth && uint64_t{y} + height <= frameHeight;
  }
  friend bool operator==(const Rect&, const Rect&) = default;
};

/// An axis-aligned box; an empty box has min > max.
struct Aabb {
  glm::vec3 min{std::numeric_limits<float>::max()};
  glm::vec3 max{std::numeric_limits<float>::lowest()};

  /// True when no point was added.
  bool empty() const { return min.x > max.x; }
  /// Grows the box to contain p.
  void extend(const glm::vec3& p) {
    min = glm::min(min, p);
    max = glm::max(max, p);
  }
  /// Grows the box to contain other.
  void extend(const Aabb& other) {
    if (!other.empty()) {
      extend(other.min);
      extend(other.max);
    }
  }
  glm::vec3 center() const { return (min + max) * 0.5f; }
  glm::vec3 extent() const { return max - min; }
  /// Corner i (bit 0: x, bit 1: y, bit 2: z pick max).
  glm::vec3 corner(int i) const {
    return {(i & 1) ? max.x : min.x, (i & 2) ? max.y : min.y, (i & 4) ? max.z : min.z};
  }
};

}  // namespace sb

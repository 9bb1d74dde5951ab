#pragma once
// Small value types shared by scene, camera, renderer and partitioners.
#include <cmath>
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
  glm::vec3 corner(int i) const { return {(i & 1) ? max.x : min.x, (i & 2) ? max.y : min.y, (i & 4) ? max.z : min.z}; }
};

/// A box with its own orthonormal axes: centre + sum of +-halfExtent[i] * axis[i].
struct OrientedBox {
  glm::vec3 center{0.0f};
  glm::vec3 axis[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  glm::vec3 halfExtent{0.0f};

  /// Corner i (bit k set: +halfExtent[k] along axis k).
  glm::vec3 corner(int i) const {
    glm::vec3 p = center;
    for (int k = 0; k < 3; ++k) p += axis[k] * ((i >> k) & 1 ? halfExtent[k] : -halfExtent[k]);
    return p;
  }
  /// True when p is inside, with a relative tolerance for rounding.
  bool contains(const glm::vec3& p, float tolerance = 1e-4f) const {
    const glm::vec3 d = p - center;
    for (int k = 0; k < 3; ++k) {
      const float slack = tolerance * (1.0f + halfExtent[k] + glm::length(center));
      if (std::abs(glm::dot(d, axis[k])) > halfExtent[k] + slack) return false;
    }
    return true;
  }
};

}  // namespace sb

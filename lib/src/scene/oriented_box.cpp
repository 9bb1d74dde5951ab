// Oriented bounding boxes from the principal axes of the points' covariance.
#include <algorithm>
#include <cmath>

#include "sortboth/scene.hpp"

namespace sb {
namespace {

// Eigenvectors of a symmetric 3x3 matrix by cyclic Jacobi rotations (columns of the result).
glm::dmat3 eigenvectors(glm::dmat3 a) {
  glm::dmat3 v(1.0);
  for (int sweep = 0; sweep < 32; ++sweep) {
    const double off = a[1][0] * a[1][0] + a[2][0] * a[2][0] + a[2][1] * a[2][1];
    if (off < 1e-30) break;
    for (int p = 0; p < 2; ++p) {
      for (int q = p + 1; q < 3; ++q) {
        if (std::abs(a[q][p]) < 1e-300) continue;
        const double theta = (a[q][q] - a[p][p]) / (2.0 * a[q][p]);
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        glm::dmat3 r(1.0);
        r[p][p] = c;  // column-major: r[col][row]
        r[q][q] = c;
        r[q][p] = s;
        r[p][q] = -s;
        a = glm::transpose(r) * a * r;
        v = v * r;
      }
    }
  }
  return v;
}

OrientedBox fitAlong(const std::vector<glm::vec3>& points, const glm::dvec3 axes[3]) {
  glm::dvec3 lo(std::numeric_limits<double>::max()), hi(std::numeric_limits<double>::lowest());
  for (const glm::vec3& p : points) {
    for (int k = 0; k < 3; ++k) {
      const double d = glm::dot(glm::dvec3(p), axes[k]);
      lo[k] = std::min(lo[k], d);
      hi[k] = std::max(hi[k], d);
    }
  }
  OrientedBox box;
  glm::dvec3 center(0.0);
  for (int k = 0; k < 3; ++k) {
    center += axes[k] * (0.5 * (lo[k] + hi[k]));
    box.axis[k] = glm::vec3(axes[k]);
  }
  box.center = glm::vec3(center);
  // Inflated by a hair so that float rounding never leaves a vertex outside.
  const double scale = glm::length(center) + glm::length(hi - lo) + 1e-30;
  box.halfExtent = glm::vec3(0.5 * (hi - lo) + glm::dvec3(scale * 1e-6));
  return box;
}

double volume(const OrientedBox& b) { return double(b.halfExtent.x) * b.halfExtent.y * b.halfExtent.z; }

}  // namespace

OrientedBox fitOrientedBox(const std::vector<glm::vec3>& points) {
  if (points.empty()) return {};
  glm::dvec3 mean(0.0);
  for (const glm::vec3& p : points) mean += glm::dvec3(p);
  mean /= static_cast<double>(points.size());
  glm::dmat3 covariance(0.0);
  for (const glm::vec3& p : points) {
    const glm::dvec3 d = glm::dvec3(p) - mean;
    covariance += glm::outerProduct(d, d);
  }
  const glm::dmat3 v = eigenvectors(covariance);
  glm::dvec3 principal[3] = {glm::normalize(v[0]), glm::normalize(v[1]), glm::dvec3(0.0)};
  principal[1] = glm::normalize(principal[1] - principal[0] * glm::dot(principal[0], principal[1]));
  principal[2] = glm::cross(principal[0], principal[1]);
  const glm::dvec3 world[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const bool valid = std::isfinite(principal[2].x) && std::isfinite(principal[2].y) && std::isfinite(principal[2].z);
  const OrientedBox aligned = fitAlong(points, world);
  if (!valid) return aligned;
  const OrientedBox oriented = fitAlong(points, principal);
  // PCA is not always tighter (e.g. for boxy clusters): keep the smaller box.
  return volume(oriented) < volume(aligned) ? oriented : aligned;
}

}  // namespace sb

// Camera framing and depth-slab boundaries.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>

#include "sortboth/camera.hpp"
#include "sortboth/error.hpp"
#include "sortboth/slabs.hpp"

namespace sb {
namespace {

Aabb unitBox() {
  Aabb box;
  box.extend(glm::vec3(-1, -2, -0.5f));
  box.extend(glm::vec3(3, 1, 2));
  return box;
}

TEST(Camera, OrbitKeepsTheWholeBoxInsideTheFrustum) {
  for (float az : {0.0f, 45.0f, 200.0f}) {
    for (float aspect : {0.5f, 1.0f, 2.0f}) {
      const Camera c = Camera::orbit(unitBox(), {az, 25.0f, 1.0f}, aspect);
      for (int i = 0; i < 8; ++i) {
        const glm::vec4 clip = c.viewProjection() * glm::vec4(unitBox().corner(i), 1.0f);
        const glm::vec3 ndc = glm::vec3(clip) / clip.w;
        EXPECT_GT(clip.w, 0.0f);
        EXPECT_LE(std::abs(ndc.x), 1.0f);
        EXPECT_LE(std::abs(ndc.y), 1.0f);
        EXPECT_GE(ndc.z, 0.0f);
        EXPECT_LE(ndc.z, 1.0f);
      }
    }
  }
}

TEST(Camera, PanningMovesTheViewAcrossWithoutChangingDepth) {
  const Camera still = Camera::orbit(unitBox(), {40, 20, 1}, 1.5f);
  const Camera panned = Camera::orbit(unitBox(), {40, 20, 1, 0.5f, -0.25f}, 1.5f);
  const glm::vec4 c = still.viewProjection() * glm::vec4(unitBox().center(), 1.0f);
  const glm::vec4 p = panned.viewProjection() * glm::vec4(unitBox().center(), 1.0f);
  EXPECT_NEAR(c.x / c.w, 0.0f, 1e-5f);
  EXPECT_LT(p.x / p.w, -0.1f);   // the view moved right: the centre moves left
  EXPECT_LT(p.y / p.w, -0.05f);  // panned down: the centre moves up the image (NDC y points down)
  EXPECT_EQ(panned.nearPlane, still.nearPlane);
  EXPECT_EQ(panned.farPlane, still.farPlane);
  EXPECT_NEAR(p.z / p.w, c.z / c.w, 1e-5f);
  // No pan is the camera of before, bit for bit.
  EXPECT_EQ(Camera::orbit(unitBox(), {40, 20, 1, 0, 0}, 1.5f).view, still.view);
}

TEST(Camera, WindowDepthGrowsWithDistance) {
  const Camera c = Camera::orbit(unitBox(), {}, 1.3f);
  EXPECT_NEAR(c.windowDepth(c.nearPlane), 0.0f, 1e-6f);
  EXPECT_NEAR(c.windowDepth(c.farPlane), 1.0f, 1e-6f);
  float previous = -1.0f;
  for (float d = c.nearPlane; d < c.farPlane; d += (c.farPlane - c.nearPlane) / 50.0f) {
    EXPECT_GT(c.windowDepth(d), previous);
    previous = c.windowDepth(d);
  }
}

TEST(Slabs, BoundariesAreOrderedOpenEndedAndSharedExactly) {
  const Camera c = Camera::orbit(unitBox(), {10.0f, -30.0f, 1.2f}, 1.0f);
  for (uint32_t k : {1u, 2u, 3u, 5u, 8u}) {
    const std::vector<float> b = equalSlabBoundaries(c, unitBox(), k);
    ASSERT_EQ(b.size(), k + 1);
    EXPECT_EQ(b.front(), -std::numeric_limits<float>::infinity());
    EXPECT_EQ(b.back(), std::numeric_limits<float>::infinity());
    for (uint32_t i = 0; i + 1 < b.size(); ++i) EXPECT_LT(b[i], b[i + 1]);
    for (uint32_t i = 0; i + 1 < k; ++i) {
      // The far boundary of slab i is bit-for-bit the near boundary of slab i + 1.
      EXPECT_EQ(std::bit_cast<uint32_t>(equalSlab(c, unitBox(), i, k).back),
                std::bit_cast<uint32_t>(equalSlab(c, unitBox(), i + 1, k).front));
    }
  }
}

TEST(Slabs, InvalidSlabsAreRejected) {
  const Camera c = Camera::orbit(unitBox(), {}, 1.0f);
  EXPECT_THROW(equalSlab(c, unitBox(), 3, 3), Error);
  EXPECT_THROW(equalSlabBoundaries(c, unitBox(), 0), Error);
  EXPECT_THROW(slabFromEyeDistances(c, 5.0f, 5.0f), Error);
  const DepthSlab s = slabFromEyeDistances(c, c.nearPlane, c.farPlane);
  EXPECT_NEAR(s.front, 0.0f, 1e-6f);
  EXPECT_NEAR(s.back, 1.0f, 1e-6f);
  EXPECT_FALSE(DepthSlab{}.limited());
  EXPECT_TRUE(s.limited());
}

}  // namespace
}  // namespace sb

// Owner colours: golden-ratio hues, so neighbouring indices differ.
#include "pipeline/owner_overlay.hpp"

#include <cmath>

namespace sb::detail {
namespace {

glm::vec3 falseColour(uint32_t i) {
  const float h = std::fmod(0.13f + 0.618034f * float(i), 1.0f) * 6.0f;
  const float x = 1.0f - std::abs(std::fmod(h, 2.0f) - 1.0f);
  const glm::vec3 rgb = h < 1   ? glm::vec3(1, x, 0)
                        : h < 2 ? glm::vec3(x, 1, 0)
                        : h < 3 ? glm::vec3(0, 1, x)
                        : h < 4 ? glm::vec3(0, x, 1)
                        : h < 5 ? glm::vec3(x, 0, 1)
                                : glm::vec3(1, 0, x);
  return 0.25f + 0.75f * rgb;
}

}  // namespace

Image ownerLayer(const Image& layer, uint32_t node) {
  Image ids(layer.width(), layer.height());
  const glm::vec3 c = falseColour(node);
  for (uint32_t y = 0; y < layer.height(); ++y)
    for (uint32_t x = 0; x < layer.width(); ++x)
      if (layer.pixel(x, y)[3] > 0) ids.setPixelValue(x, y, glm::vec4(c, 1.0f));
  return ids;
}

void decorateOwnerTile(Image& owners, uint32_t cluster) {
  const glm::vec3 dim = falseColour(cluster + 101) * 0.35f;
  for (uint32_t y = 0; y < owners.height(); ++y)
    for (uint32_t x = 0; x < owners.width(); ++x) {
      const bool border = x == 0 || y == 0;
      const glm::vec4 v = owners.pixelValue(x, y);
      owners.setPixelValue(x, y, border ? glm::vec4(1) : v.a > 0 ? v : glm::vec4(dim, 1.0f));
    }
}

}  // namespace sb::detail

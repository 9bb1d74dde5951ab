// compare_images A B [CLOSE FAR_SHARE]: exit 0 when the images are identical, or, with a
// tolerance, when every pixel is within CLOSE/255 except at most FAR_SHARE of them;
// 1 (with the counts) when not, 2 on bad input.
#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "sortboth/error.hpp"
#include "sortboth/image_io.hpp"

int main(int argc, char** argv) {
  if (argc != 3 && argc != 5) {
    std::fprintf(stderr, "usage: compare_images A B [CLOSE_IN_255THS FAR_SHARE]\n");
    return 2;
  }
  try {
    const sb::Image a = sb::readImage(argv[1]), b = sb::readImage(argv[2]);
    const sb::ImageDifference d = sb::compareImages(a, b);
    if (d.identical()) return 0;
    if (argc == 5 && d.sameShape) {
      const double close = std::atof(argv[3]) / 255.0 + 1e-6, allowed = std::atof(argv[4]);
      uint64_t far = 0;
      for (uint32_t y = 0; y < a.height(); ++y)
        for (uint32_t x = 0; x < a.width(); ++x) {
          const glm::vec4 e = glm::abs(a.pixelValue(x, y) - b.pixelValue(x, y));
          far += std::max(std::max(e.r, e.g), std::max(e.b, e.a)) > close ? 1 : 0;
        }
      if (double(far) <= allowed * double(a.pixelCount())) return 0;
      std::fprintf(stderr, "%s vs %s: %llu pixels beyond %s/255 (allowed %.2f %%)\n", argv[1], argv[2],
                   static_cast<unsigned long long>(far), argv[3], allowed * 100.0);
      return 1;
    }
    std::fprintf(stderr, "%s vs %s: %llu pixels differ, max %.2f/255%s\n", argv[1], argv[2],
                 static_cast<unsigned long long>(d.differingPixels), d.maxDifference * 255.0f, d.sameShape ? "" : " (shapes differ)");
    return 1;
  } catch (const sb::Error& e) {
    std::fprintf(stderr, "compare_images: %s\n", e.what());
    return 2;
  }
}

// compare_images [--rgb] A B [CLOSE FAR_SHARE]: exit 0 when the images are identical, or,
// with a tolerance, when every pixel is within CLOSE/255 except at most FAR_SHARE of them;
// 1 (with the counts) when not, 2 on bad input. --rgb compares the colour channels only,
// of images whose formats may differ (the live viewer's RGB PNG of a frame over black
// against the frame's EXR); without a tolerance they must then be equal at 8 bits.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "sortboth/error.hpp"
#include "sortboth/image_io.hpp"

int main(int argc, char** argv) {
  const bool rgbOnly = argc > 1 && std::strcmp(argv[1], "--rgb") == 0;
  if (rgbOnly) {
    --argc;
    ++argv;
  }
  if (argc != 3 && argc != 5) {
    std::fprintf(stderr, "usage: compare_images [--rgb] A B [CLOSE_IN_255THS FAR_SHARE]\n");
    return 2;
  }
  try {
    const sb::Image a = sb::readImage(argv[1]), b = sb::readImage(argv[2]);
    const sb::ImageDifference d = sb::compareImages(a, b);
    if (d.identical() && !rgbOnly) return 0;
    const bool sameSize = a.width() == b.width() && a.height() == b.height();
    if ((argc == 5 && d.sameShape) || (rgbOnly && sameSize)) {
      const double close = (argc == 5 ? std::atof(argv[3]) : 0.5) / 255.0 + 1e-6,
                   allowed = argc == 5 ? std::atof(argv[4]) : 0.0;
      uint64_t far = 0;
      for (uint32_t y = 0; y < a.height(); ++y)
        for (uint32_t x = 0; x < a.width(); ++x) {
          const glm::vec4 e = glm::abs(a.pixelValue(x, y) - b.pixelValue(x, y));
          far += std::max(std::max(e.r, e.g), std::max(e.b, rgbOnly ? 0.0f : e.a)) > close ? 1 : 0;
        }
      if (double(far) <= allowed * double(a.pixelCount())) return 0;
      std::fprintf(stderr, "%s vs %s: %llu pixels beyond %s/255 (allowed %.2f %%)\n", argv[1], argv[2],
                   static_cast<unsigned long long>(far), argc == 5 ? argv[3] : "0.5", allowed * 100.0);
      return 1;
    }
    std::fprintf(stderr, "%s vs %s: %llu pixels differ, max %.2f/255%s\n", argv[1], argv[2],
                 static_cast<unsigned long long>(d.differingPixels), d.maxDifference * 255.0f,
                 d.sameShape ? "" : " (shapes differ)");
    return 1;
  } catch (const sb::Error& e) {
    std::fprintf(stderr, "compare_images: %s\n", e.what());
    return 2;
  }
}

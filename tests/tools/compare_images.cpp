// compare_images A B: exit 0 when the two images are identical, 1 (with the counts) when not.
#include <cstdio>

#include "sortboth/error.hpp"
#include "sortboth/image_io.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: compare_images A B\n");
    return 2;
  }
  try {
    const sb::ImageDifference d = sb::compareImages(sb::readImage(argv[1]), sb::readImage(argv[2]));
    if (d.identical()) return 0;
    std::fprintf(stderr, "%s vs %s: %llu pixels differ, max %.2f/255%s\n", argv[1], argv[2],
                 static_cast<unsigned long long>(d.differingPixels), d.maxDifference * 255.0f, d.sameShape ? "" : " (shapes differ)");
    return 1;
  } catch (const sb::Error& e) {
    std::fprintf(stderr, "compare_images: %s\n", e.what());
    return 2;
  }
}

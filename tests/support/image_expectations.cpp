#include "support/image_expectations.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "sortboth/image_io.hpp"

namespace sb::test {

std::string testOutputFolder() {
  const char* folder = std::getenv("SB_TEST_OUTPUT");
  return folder && *folder ? folder : "test-output";
}

::testing::AssertionResult imagesMatch(const Image& expected, const Image& actual, const std::string& name,
                                       const ImageTolerance& tolerance) {
  const ImageDifference diff = compareImages(expected, actual);
  uint64_t far = 0;
  if (diff.sameShape && diff.differingPixels > 0) {
    for (uint32_t y = 0; y < expected.height(); ++y) {
      for (uint32_t x = 0; x < expected.width(); ++x) {
        const glm::vec4 d = glm::abs(expected.pixelValue(x, y) - actual.pixelValue(x, y));
        far += std::max(std::max(d.r, d.g), std::max(d.b, d.a)) > tolerance.close ? 1 : 0;
      }
    }
  }
  const double farShare =
      expected.pixelCount() ? static_cast<double>(far) / static_cast<double>(expected.pixelCount()) : 0.0;
  if (diff.sameShape && farShare <= tolerance.farShare) return ::testing::AssertionSuccess();
  std::ostringstream message;
  message << name << ": " << diff.differingPixels << " of " << expected.pixelCount() << " pixels differ, " << far
          << " by more than " << tolerance.close * 255.0f << "/255 (" << farShare * 100.0 << " %, allowed "
          << tolerance.farShare * 100.0 << " %), max difference " << diff.maxDifference * 255.0f << "/255";
  if (!diff.sameShape) {
    message << "; shapes differ: " << expected.width() << "x" << expected.height() << " vs " << actual.width() << "x"
            << actual.height();
  }
  try {
    const std::filesystem::path folder = testOutputFolder();
    std::filesystem::create_directories(folder);
    writeImage(folder / (name + "_expected.png"), expected);
    writeImage(folder / (name + "_actual.png"), actual);
    writeImage(folder / (name + "_diff.png"), differenceImage(expected, actual));
    message << "; pictures in " << std::filesystem::absolute(folder).string();
  } catch (const std::exception& e) {
    message << "; could not save pictures: " << e.what();
  }
  return ::testing::AssertionFailure() << message.str();
}

}  // namespace sb::test

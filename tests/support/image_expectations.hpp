#pragma once
// EXPECT_IMAGE-style checks: on failure the expected, actual and difference pictures
// are written to $SB_TEST_OUTPUT (default ./test-output) so a person can look at them.
#include <gtest/gtest.h>

#include <string>

#include "sortboth/image.hpp"

namespace sb::test {

/// Tolerance of an image comparison.
/// Pixels whose largest channel difference is at most `close` pass; at most
/// `farShare` of all pixels may differ by more. The default is bit-exact.
struct ImageTolerance {
  float close = 0.0f;     ///< [0, 1] units
  double farShare = 0.0;  ///< share of pixels allowed beyond `close`
};

/// Compares and, when outside tolerance, saves <name>_{expected,actual,diff}.png.
::testing::AssertionResult imagesMatch(const Image& expected, const Image& actual, const std::string& name,
                                       const ImageTolerance& tolerance = {});

/// Where failing tests write pictures.
std::string testOutputFolder();

}  // namespace sb::test

#define EXPECT_IMAGES_EQUAL(expected, actual, name) EXPECT_TRUE(::sb::test::imagesMatch((expected), (actual), (name)))

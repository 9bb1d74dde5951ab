// The command-line value formats.
#include <gtest/gtest.h>

#include "common/arguments.hpp"
#include "sortboth/error.hpp"

namespace sb::cli {
namespace {

TEST(Arguments, SizesRectsSlabsAndLists) {
  EXPECT_EQ(parseSize("1280x960").width, 1280u);
  EXPECT_EQ(parseSize("7x3").height, 3u);
  EXPECT_EQ(parseRect("1,2,30,40"), (Rect{1, 2, 30, 40}));
  EXPECT_EQ(parseSlabIndex("2/5"), std::make_pair(2u, 5u));
  EXPECT_EQ(parseFloatPair("1.5,20"), std::make_pair(1.5f, 20.0f));
  EXPECT_EQ(parseView("10,-20,1.5").elevationDeg, -20.0f);
  EXPECT_EQ(parseCountList("100000,500000"), (std::vector<uint64_t>{100000, 500000}));
}

TEST(Arguments, MalformedValuesAreRejected) {
  for (const char* bad : {"0x10", "10x0", "10", "10x", "x10", "-5x5", "10x10x1", "axb", "99999999999x1"}) {
    EXPECT_THROW(parseSize(bad), Error) << bad;
  }
  EXPECT_THROW(parseRect("1,2,3"), Error);
  EXPECT_THROW(parseRect("1,2,3,-4"), Error);
  EXPECT_THROW(parseSlabIndex("2"), Error);
  EXPECT_THROW(parseFloatPair("1,nan"), Error);
  EXPECT_THROW(parseView("1,2,0"), Error);
  EXPECT_THROW(parseCountList("1,,2"), Error);
  EXPECT_THROW(parseCountList("0"), Error);
}

}  // namespace
}  // namespace sb::cli

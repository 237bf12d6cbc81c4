// The tools' shared median (fss/tools/stats.h): odd and even counts, order, empty input.
#include <cmath>

#include <gtest/gtest.h>

#include "fss/tools/stats.h"

namespace fss {
namespace {

TEST(Stats, MedianOfOddCountIsTheMiddleValue) {
  EXPECT_EQ(median({5.0, 1.0, 3.0}), 3.0);
  EXPECT_EQ(median({2.5}), 2.5);
}

TEST(Stats, MedianOfEvenCountIsTheMeanOfTheTwoMiddleValues) {
  EXPECT_EQ(median({4.0, 1.0, 3.0, 10.0}), 3.5);
  EXPECT_EQ(median({7.0, 7.0}), 7.0);
  // The lower middle is not where a sort would leave it: nth_element's front half is unordered.
  EXPECT_EQ(median({9.0, 8.0, 1.0, 2.0, 6.0, 5.0}), 5.5);
}

TEST(Stats, MedianOfNothingIsNaN) { EXPECT_TRUE(std::isnan(median({}))); }

}  // namespace
}  // namespace fss

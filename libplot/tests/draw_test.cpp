// The internal drawing helpers (src/draw.hpp): axis ticks on extreme ranges.
#include "../src/draw.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

TEST(NiceTicks, RoundValuesOnOrdinaryRanges) {
  double step = 0;
  const std::vector<double> t = fg::plot::nice_ticks(0.0, 1.0, 5, &step);
  EXPECT_DOUBLE_EQ(step, 0.2);
  ASSERT_EQ(t.size(), 6u);
  EXPECT_DOUBLE_EQ(t.front(), 0.0);
  EXPECT_DOUBLE_EQ(t.back(), 1.0);
}

// 1e308 ranges overflowed hi - lo and appended NaN ticks forever; a range narrow against its
// magnitude repeated one value forever. Now: finite, strictly increasing, bounded in number.
TEST(NiceTicks, ExtremeRangesEndWithFewFiniteTicks) {
  const double big = std::numeric_limits<double>::max();
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const auto& [lo, hi] : std::vector<std::pair<double, double>>{
           {-big, big}, {-1e308, 1e308}, {0, inf}, {nan, 1}, {1e300, 1e300 * (1 + 1e-15)}, {1e17, 1e17 + 64}, {0, 5e-324}}) {
    double step = 1;
    const std::vector<double> t = fg::plot::nice_ticks(lo, hi, 8, &step);
    EXPECT_LE(t.size(), 36u) << lo << " " << hi;
    for (std::size_t i = 0; i < t.size(); ++i) {
      EXPECT_TRUE(std::isfinite(t[i])) << lo << " " << hi;
      if (i) {
        EXPECT_GT(t[i], t[i - 1]) << lo << " " << hi;
      }
    }
  }
}

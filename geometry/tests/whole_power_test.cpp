#include "geometry/whole_power.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace {

// Against std::pow: within a few ulps for whole exponents (the multiplications round once each),
// exact for 0, 1 and powers of two of exact squares; non-whole exponents are std::pow itself.
TEST(WholePower, AgreesWithPowToAFewUlps) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(0.0, 3.0);
  for (int t = 0; t < 2000; ++t) {
    const double x = U(rng);
    for (unsigned k = 0; k <= 16; ++k) {
      const double ref = std::pow(x, static_cast<double>(k));
      EXPECT_NEAR(fg::whole_power(x, k), ref, 8.0 * k * 1.2e-16 * ref) << x << " " << k;
      EXPECT_EQ(fg::power_of(x, k), fg::whole_power(x, k));
    }
    EXPECT_EQ(fg::power_of(x, 2.5), std::pow(x, 2.5));
    EXPECT_EQ(fg::power_of(x, 65.0), std::pow(x, 65.0));  // beyond the whole-number range
  }
  EXPECT_EQ(fg::whole_power(0.0, 0), 1.0);
  EXPECT_EQ(fg::whole_power(0.0, 6), 0.0);
  EXPECT_EQ(fg::whole_power(2.0, 10), 1024.0);
  EXPECT_EQ(fg::whole_power(1.5, 1), 1.5);
}

}  // namespace

// x^k for a whole k by repeated squaring (multiply in the squares of the bits set in k, lowest
// bit first): a few multiplications instead of std::pow, within a few ulps of it, and the same
// bits wherever it is used (the ray, the segment minimiser, the proxy fit's first pass).
#pragma once
#include <cmath>

namespace fg {

inline double whole_power(double x, unsigned k) {
  double r = 1.0;
  for (; k; k >>= 1, x *= x)
    if (k & 1u) r *= x;
  return r;
}

// x^e for x >= 0: whole_power when e is a whole number in [0, 64], else std::pow.
inline double power_of(double x, double e) {
  if (e >= 0.0 && e <= 64.0 && e == std::floor(e)) return whole_power(x, static_cast<unsigned>(e));
  return std::pow(x, e);
}

}  // namespace fg

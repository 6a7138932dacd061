#include "safety/segment_sigma.hpp"

#include <algorithm>
#include <cmath>

namespace fg {

SegmentSigma segment_min_sigma(const SuperEllipsoid& se, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               double s_tol) {
  const Eigen::Vector3d d = b - a;
  auto at = [&](double s) { return Eigen::Vector3d(a + s * d); };
  auto slope = [&](double s) { return se.gradient(at(s)).dot(d); };  // d sigma / ds
  SegmentSigma r;
  double lo = 0.0, hi = 1.0;
  if (d.squaredNorm() == 0.0 || slope(0.0) >= 0.0) {
    r.s = 0.0;
  } else if (slope(1.0) <= 0.0) {
    r.s = 1.0;
  } else {
    double s = 0.5;
    for (int it = 0; it < 200 && hi - lo > s_tol; ++it) {
      const Eigen::Vector3d p = at(s);
      const double g = se.gradient(p).dot(d);
      if (g < 0.0)
        lo = s;
      else
        hi = s;
      const double c = d.dot(se.hessian(p) * d);  // d^2 sigma / ds^2 >= 0
      double next = c > 0.0 ? s - g / c : 0.5 * (lo + hi);
      if (!(next > lo && next < hi) || it % 4 == 3) next = 0.5 * (lo + hi);  // keep the bracket shrinking
      if (std::abs(next - s) <= 0.25 * s_tol) {
        lo = hi = next;
        s = next;
        break;
      }
      s = next;
    }
    r.s = std::clamp(0.5 * (lo + hi), 0.0, 1.0);
  }
  r.p = at(r.s);
  r.sigma = se.sigma(r.p);
  return r;
}

double point_segment_distance(const Eigen::Vector3d& c, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double l2 = d.squaredNorm();
  const double s = l2 > 0.0 ? std::clamp((c - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return (a + s * d - c).norm();
}

double segment_sigma_lower_bound(const SuperEllipsoid& se, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double D = point_segment_distance(se.center, a, b);
  const double x = D / (std::sqrt(3.0) * se.semi_axes.maxCoeff());
  return std::pow(x, 2.0 * se.exponent) - 1.0;
}

}  // namespace fg

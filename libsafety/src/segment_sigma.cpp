#include "safety/segment_sigma.hpp"

#include <algorithm>
#include <cmath>

namespace fg {

namespace {
// The segment in the super-ellipsoid's scaled local frame: u(s) = ua + s ud, u = R^T (p - c) / s_axes,
// so sigma(s) = sum_i |u_i(s)|^(2n) - 1 with no matrix product per evaluation.
struct ScaledSegment {
  Eigen::Vector3d ua, ud;
  ScaledSegment(const SuperEllipsoid& se, const Eigen::Vector3d& a, const Eigen::Vector3d& b)
      : ua(se.local(a).cwiseQuotient(se.semi_axes)),
        ud((se.rotation.transpose() * (b - a)).cwiseQuotient(se.semi_axes)) {}
};
}  // namespace

SegmentSigma segment_min_sigma(const SuperEllipsoid& se, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               double s_tol) {
  const Eigen::Vector3d d = b - a;
  const ScaledSegment g(se, a, b);
  const double two_n = 2.0 * se.exponent;
  // d sigma / ds and d^2 sigma / ds^2 at s, with one power per axis: |u|^(2n-2).
  auto derivs = [&](double s, double& slope, double& curv) {
    slope = curv = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double u = g.ua[i] + s * g.ud[i], au = std::abs(u);
      const double p2 = se.exponent == 1.0 ? 1.0 : std::pow(au, two_n - 2.0);  // |u|^(2n-2)
      slope += two_n * p2 * u * g.ud[i];                                           // 2n |u|^(2n-2) u ud
      curv += two_n * (two_n - 1.0) * p2 * g.ud[i] * g.ud[i];
    }
  };
  SegmentSigma r;
  double lo = 0.0, hi = 1.0, slope = 0.0, curv = 0.0;
  bool at_end = d.squaredNorm() == 0.0;
  if (!at_end) {
    derivs(0.0, slope, curv);
    at_end = slope >= 0.0;
  }
  if (at_end) {
    r.s = 0.0;
  } else if (derivs(1.0, slope, curv), slope <= 0.0) {
    r.s = 1.0;
  } else {
    double s = 0.5;
    for (int it = 0; it < 200 && hi - lo > s_tol; ++it) {
      derivs(s, slope, curv);
      if (slope < 0.0)
        lo = s;
      else
        hi = s;
      double next = curv > 0.0 ? s - slope / curv : 0.5 * (lo + hi);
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
  r.p = a + r.s * d;
  r.sigma = se.sigma(r.p);
  return r;
}

double point_segment_distance(const Eigen::Vector3d& c, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double l2 = d.squaredNorm();
  const double s = l2 > 0.0 ? std::clamp((c - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return (a + s * d - c).norm();
}

double scaled_segment_distance2(const SuperEllipsoid& se, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const ScaledSegment g(se, a, b);
  const double Du = point_segment_distance(Eigen::Vector3d::Zero(), g.ua, g.ua + g.ud);
  return Du * Du;
}

double segment_sigma_lower_bound(const SuperEllipsoid& se, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  // |u|_2 >= D_u on the segment; power means: sum |u_i|^(2n) >= 3 (|u|_2^2 / 3)^n.
  const double lb = 3.0 * std::pow(scaled_segment_distance2(se, a, b) / 3.0, se.exponent) - 1.0;
  // Rounding: the bound is used to skip pairs; shave a relative 1e-12 (and never above sigma at
  // a segment end, which it bounds exactly in exact arithmetic).
  return lb - 1e-12 * std::abs(lb + 1.0);
}

double segment_distance_lower_bound(const SuperEllipsoid& se, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  // (1) The set lies in its box, so within |s|_2 of the centre.
  const double by_centre = point_segment_distance(se.center, a, b) - se.semi_axes.norm();
  // (2) The gauge g(p) = |u|_(2n) is a norm of p - c; with q in the set (g(q) <= 1),
  // g(p) <= g(q) + g(p - q) <= 1 + |p - q|_2 / s_min, so dist >= (g(p) - 1) s_min, and
  // |u|_(2n) >= 3^(1/(2n) - 1/2) |u|_2 >= 3^(1/(2n) - 1/2) D_u on the segment.
  const ScaledSegment g(se, a, b);
  const double Du = point_segment_distance(Eigen::Vector3d::Zero(), g.ua, g.ua + g.ud);
  const double gauge = std::pow(3.0, 1.0 / (2.0 * se.exponent) - 0.5) * Du;
  const double by_gauge = (gauge - 1.0) * se.semi_axes.minCoeff();
  return (1.0 - 1e-12) * std::max(by_centre, by_gauge);
}

}  // namespace fg

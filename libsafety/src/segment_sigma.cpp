#include "safety/segment_sigma.hpp"

#include <algorithm>
#include <cmath>

#include "geometry/whole_power.hpp"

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
                               double s_tol, double s_hint) {
  const Eigen::Vector3d d = b - a;
  const ScaledSegment g(se, a, b);
  const double two_n = 2.0 * se.exponent;
  // d sigma / ds and d^2 sigma / ds^2 at s, with one power per axis: |u|^(2n-2).
  auto derivs = [&](double s, double& slope, double& curv) {
    slope = curv = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double u = g.ua[i] + s * g.ud[i], au = std::abs(u);
      const double p2 = power_of(au, two_n - 2.0);  // |u|^(2n-2)
      slope += two_n * p2 * u * g.ud[i];                                           // 2n |u|^(2n-2) u ud
      curv += two_n * (two_n - 1.0) * p2 * g.ud[i] * g.ud[i];
    }
  };
  SegmentSigma r;
  double lo = 0.0, hi = 1.0, slope = 0.0, curv = 0.0, s = 0.5;
  bool search = d.squaredNorm() != 0.0;  // a point: s = 0
  // Ends first: the slope's sign there decides an end minimum (convexity). With a hint at an
  // end, only that end is tried first; with one inside, the search starts there (the bracket
  // stays [0, 1], so a wrong hint costs steps, never the result).
  const bool hint_in = s_hint > 0.0 && s_hint < 1.0;
  if (search && s_hint == 1.0) {
    derivs(1.0, slope, curv);
    if (slope <= 0.0) r.s = 1.0, search = false;
  }
  if (search && !hint_in) {
    derivs(0.0, slope, curv);
    if (slope >= 0.0) r.s = 0.0, search = false;
  }
  if (search && !hint_in && s_hint != 1.0) {
    derivs(1.0, slope, curv);
    if (slope <= 0.0) r.s = 1.0, search = false;
  }
  if (search) {
    if (hint_in) s = s_hint;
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
    // From an inside hint, a bracket that never left an end converged onto that end: the end
    // itself when its slope says so (as the ends-first order would have found it).
    if (hint_in && lo == 0.0 && (derivs(0.0, slope, curv), slope >= 0.0)) r.s = 0.0;
    if (hint_in && hi == 1.0 && (derivs(1.0, slope, curv), slope <= 0.0)) r.s = 1.0;
  }
  r.p = a + r.s * d;
  r.sigma = se.sigma(r.p);
  return r;
}

bool segment_enters(const SuperEllipsoid& se, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const ScaledSegment g(se, a, b);
  const double two_n = 2.0 * se.exponent;
  // sigma(s) and its slope, one power per axis (sigma = sum |u|^(2n-2) u^2 - 1).
  auto eval = [&](double s, double& f, double& slope) {
    f = -1.0;
    slope = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double u = g.ua[i] + s * g.ud[i];
      const double p2 = power_of(std::abs(u), two_n - 2.0);
      f += p2 * u * u;
      slope += two_n * p2 * u * g.ud[i];
    }
  };
  double lo = 0.0, hi = 1.0, flo, slo, fhi, shi;
  eval(0.0, flo, slo);
  if (flo <= 0.0) return true;
  if (slo >= 0.0 || g.ud.squaredNorm() == 0.0) return false;  // convex: the minimum is at s = 0
  eval(1.0, fhi, shi);
  if (fhi <= 0.0) return true;
  if (shi <= 0.0) return false;  // the minimum is at s = 1
  // Inside (lo, hi), sigma >= max of the two end tangents (convexity); their crossing is the
  // lowest that bound can be. Above 0 there: never enters. Else sigma is evaluated at the
  // crossing, which becomes the new end on the side of its slope's sign.
  for (int it = 0; it < 100 && hi - lo > 1e-12; ++it) {
    const double sc = std::clamp((fhi - flo + slo * lo - shi * hi) / (slo - shi), lo, hi);
    const double bound = flo + slo * (sc - lo);
    if (bound > 1e-12 * (1.0 + std::abs(flo) + std::abs(fhi))) return false;
    // Every third step the midpoint instead, so the bracket keeps shrinking.
    const double sx = it % 3 == 2 ? 0.5 * (lo + hi) : sc;
    double f, slope;
    eval(sx, f, slope);
    if (f <= 0.0) return true;
    if (slope < 0.0)
      lo = sx, flo = f, slo = slope;
    else if (slope > 0.0)
      hi = sx, fhi = f, shi = slope;
    else
      return false;  // the minimum itself, above 0
  }
  return std::min(flo, fhi) <= 0.0;
}

double point_segment_distance(const Eigen::Vector3d& c, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double l2 = d.squaredNorm();
  const double s = l2 > 0.0 ? std::clamp((c - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return (a + s * d - c).norm();
}

double scaled_segment_distance(const SuperEllipsoid& se, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const ScaledSegment g(se, a, b);
  return point_segment_distance(Eigen::Vector3d::Zero(), g.ua, g.ua + g.ud);
}

double scaled_segment_distance2(const SuperEllipsoid& se, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double Du = scaled_segment_distance(se, a, b);
  return Du * Du;
}

double sigma_lower_bound_at_scaled_distance(double du, double exponent) {
  // |u|_2 >= D_u on the segment; power means: sum |u_i|^(2n) >= 3 (|u|_2^2 / 3)^n.
  const double lb = 3.0 * power_of(du * du / 3.0, exponent) - 1.0;
  // Rounding: the bound is used to skip pairs; shave a relative 1e-12 (and never above sigma at
  // a segment end, which it bounds exactly in exact arithmetic).
  return lb - 1e-12 * std::abs(lb + 1.0);
}

double segment_sigma_lower_bound(const SuperEllipsoid& se, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return sigma_lower_bound_at_scaled_distance(scaled_segment_distance(se, a, b), se.exponent);
}

double segment_gauge_factor(double exponent) { return std::pow(3.0, 1.0 / (2.0 * exponent) - 0.5); }

double segment_distance_lower_bound(const SuperEllipsoid& se, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return distance_lower_bound_at_scaled_distance(se, a, b, scaled_segment_distance(se, a, b),
                                                 segment_gauge_factor(se.exponent));
}

double distance_lower_bound_at_scaled_distance(const SuperEllipsoid& se, const Eigen::Vector3d& a,
                                               const Eigen::Vector3d& b, double du, double gauge_factor) {
  // (1) The set lies in its box, so within |s|_2 of the centre.
  const double by_centre = point_segment_distance(se.center, a, b) - se.semi_axes.norm();
  // (2) The gauge g(p) = |u|_(2n) is a norm of p - c; with q in the set (g(q) <= 1),
  // g(p) <= g(q) + g(p - q) <= 1 + |p - q|_2 / s_min, so dist >= (g(p) - 1) s_min, and
  // |u|_(2n) >= 3^(1/(2n) - 1/2) |u|_2 >= 3^(1/(2n) - 1/2) D_u on the segment.
  const double by_gauge = (gauge_factor * du - 1.0) * se.semi_axes.minCoeff();
  return (1.0 - 1e-12) * std::max(by_centre, by_gauge);
}

double gauge_distance_lower_bound(double du, double gauge_factor, double s_min) {
  return (1.0 - 1e-12) * ((gauge_factor * du - 1.0) * s_min);
}

double scaled_segment_outside_threshold(double exponent) {
  // D_u^2 > 3^(1 - 1/n) gives segment_sigma_lower_bound > 0 (power means, as above).
  return std::pow(3.0, 1.0 - 1.0 / exponent) * (1.0 + 1e-12);
}

}  // namespace fg

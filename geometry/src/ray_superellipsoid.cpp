#include "geometry/ray_superellipsoid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "geometry/whole_power.hpp"

namespace fg {
namespace {

// |x|^p with p = 2n; integer p (the common n = 2, 3, ...) by multiplication, which is exact
// to rounding and much faster than pow in the ray hot loop.
struct AbsPow {
  double p;
  int ip;  // p as an integer, or 0
  explicit AbsPow(double p_) : p(p_), ip(0) {
    if (p_ == std::floor(p_) && p_ <= 64) ip = int(p_);
  }
  // value, first and second derivative of |x|^p at x.
  void eval(double x, double& v, double& d1, double& d2) const {
    const double a = std::abs(x);
    double am2;  // |x|^(p-2)
    if (ip >= 2)
      am2 = whole_power(a, static_cast<unsigned>(ip - 2));
    else
      am2 = a > 0 ? std::pow(a, p - 2.0) : 0.0;
    const double am1 = am2 * a;
    v = am1 * a;
    d1 = p * (x < 0 ? -am1 : am1);
    d2 = p * (p - 1.0) * am2;
    if (p == 2.0) d2 = 2.0;
  }
};

// f(t) = sum |u0_i + t du_i|^p and its first two derivatives.
struct LineLevel {
  const Eigen::Vector3d& u0;
  const Eigen::Vector3d& du;
  AbsPow pw;
  void eval(double t, double& f, double& f1, double& f2) const {
    f = f1 = f2 = 0.0;
    for (int i = 0; i < 3; ++i) {
      double v, d1, d2;
      pw.eval(u0[i] + t * du[i], v, d1, d2);
      f += v;
      f1 += d1 * du[i];
      f2 += d2 * du[i] * du[i];
    }
  }
};

// Root of a monotone function g on [lo, hi] with sign(g(lo)) != sign(g(hi)) by Newton steps
// kept inside the bracket (bisection otherwise). which = 0: g = f - 1, which = 1: g = f'.
double bracketed_root(const LineLevel& L, double lo, double hi, double start, int which, double tol) {
  double f, f1, f2;
  L.eval(lo, f, f1, f2);
  const bool lo_positive = (which == 0 ? f - 1.0 : f1) > 0;
  double t = start;
  for (int it = 0; it < 200; ++it) {
    L.eval(t, f, f1, f2);
    const double g = which == 0 ? f - 1.0 : f1;
    const double dg = which == 0 ? f1 : f2;
    if (g == 0.0) return t;
    if ((g > 0) == lo_positive)
      lo = t;
    else
      hi = t;
    double next = dg != 0.0 ? t - g / dg : 0.5 * (lo + hi);
    if (!(next > std::min(lo, hi) && next < std::max(lo, hi))) next = 0.5 * (lo + hi);
    if (std::abs(next - t) <= tol || std::abs(hi - lo) <= tol) return next;
    t = next;
  }
  return t;
}

RayInterval ellipsoid(const Eigen::Vector3d& u0, const Eigen::Vector3d& du) {
  RayInterval r;
  const double a = du.squaredNorm();
  const double b = u0.dot(du);
  const double c = u0.squaredNorm() - 1.0;
  const double disc = b * b - a * c;
  if (disc < 0.0 || a == 0.0) return r;
  // Stable roots of a t^2 + 2 b t + c = 0.
  const double q = -(b + std::copysign(std::sqrt(disc), b));
  double t1, t2;
  if (q == 0.0) {
    t1 = t2 = 0.0;
  } else {
    t1 = q / a;
    t2 = c / q;
  }
  r.hit = true;
  r.t_enter = std::min(t1, t2);
  r.t_exit = std::max(t1, t2);
  return r;
}

}  // namespace

namespace {

// One root of f = 1 by Newton from the end `t0` of [ta, tb] (f(t0) > 1), moving inwards by
// `sign`. f is convex, so the tangent lies below f and Newton from outside never passes the
// root: the iterates are monotone. f' of the wrong sign (past the minimum) or leaving the box
// while f > 1 proves there is no root. Returns 1 on a root (t), 0 on a miss, -1 when it did not
// converge (a near-double root: the caller falls back to the bracketing method).
int newton_from_end(const LineLevel& L, double t0, double t_other, int sign, double tol, double& t) {
  t = t0;
  for (int it = 0; it < 60; ++it) {
    double f, f1, f2;
    L.eval(t, f, f1, f2);
    const double g = f - 1.0;
    if (g <= 0.0) return 1;
    if (sign * f1 >= 0.0) return 0;
    const double step = -g / f1;
    const double next = t + step;
    if (sign > 0 ? next > t_other : next < t_other) return 0;
    if (std::abs(step) <= tol) {
      t = next;
      return 1;
    }
    t = next;
  }
  return -1;
}

}  // namespace

RayInterval intersect_ray_unit_superellipsoid(const Eigen::Vector3d& u0, const Eigen::Vector3d& du,
                                              double exponent, bool need_exit) {
  if (exponent == 1.0) return ellipsoid(u0, du);
  RayInterval r;
  // Clip to the box |u_i| <= 1, which contains the solid (each term <= 1).
  double ta = -std::numeric_limits<double>::infinity();
  double tb = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    if (du[i] == 0.0) {
      if (std::abs(u0[i]) > 1.0) return r;
      continue;
    }
    double t1 = (-1.0 - u0[i]) / du[i], t2 = (1.0 - u0[i]) / du[i];
    if (t1 > t2) std::swap(t1, t2);
    ta = std::max(ta, t1);
    tb = std::min(tb, t2);
  }
  if (!(ta <= tb)) return r;
  const LineLevel L{u0, du, AbsPow(2.0 * exponent)};
  const double tol = 4.0 * std::numeric_limits<double>::epsilon() * (std::abs(ta) + std::abs(tb));
  // Fast path: Newton from each end of the box (f >= 1 there up to rounding).
  double te, tx;
  const int fe = newton_from_end(L, ta, tb, +1, tol, te);
  if (fe == 0) return r;
  if (fe == 1) {
    int fx = 1;
    tx = te;
    if (need_exit) fx = newton_from_end(L, tb, te, -1, tol, tx);
    if (fx == 1) {
      r.hit = true;
      r.t_enter = te;
      r.t_exit = std::max(te, tx);
      return r;
    }
  }
  // Near-tangent line: minimum of the convex f on [ta, tb] where f' changes sign, then each
  // root in its monotone bracket by safeguarded Newton-bisection.
  double f, f1, f2;
  double tm;
  L.eval(ta, f, f1, f2);
  if (f1 >= 0.0) {
    tm = ta;
  } else {
    L.eval(tb, f, f1, f2);
    if (f1 <= 0.0)
      tm = tb;
    else
      tm = bracketed_root(L, ta, tb, 0.5 * (ta + tb), 1, tol);
  }
  double fm;
  L.eval(tm, fm, f1, f2);
  if (fm > 1.0) return r;
  r.hit = true;
  L.eval(ta, f, f1, f2);
  r.t_enter = f <= 1.0 ? ta : bracketed_root(L, ta, tm, ta, 0, tol);
  L.eval(tb, f, f1, f2);
  r.t_exit = f <= 1.0 ? tb : bracketed_root(L, tb, tm, tb, 0, tol);
  if (r.t_enter > r.t_exit) std::swap(r.t_enter, r.t_exit);
  return r;
}

RayInterval intersect_ray_superellipsoid(const SuperEllipsoid& s, const Eigen::Vector3d& origin,
                                         const Eigen::Vector3d& direction) {
  if (!(direction.squaredNorm() > 0.0))
    throw std::invalid_argument("intersect_ray_superellipsoid: direction must be non-zero");
  const Eigen::Vector3d u0 = s.local(origin).cwiseQuotient(s.semi_axes);
  const Eigen::Vector3d du = (s.rotation.transpose() * direction).cwiseQuotient(s.semi_axes);
  return intersect_ray_unit_superellipsoid(u0, du, s.exponent);
}

}  // namespace fg

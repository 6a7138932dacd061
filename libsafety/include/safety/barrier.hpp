// One relative-degree-2 HOCBF row per super-ellipsoid on the tool tip (eq. 21):
//   psi2 = hdd + (a1 + a2) hd + a1 a2 h >= margin,
//   hd = g.v,  hdd = v^T Hh v + g.(drift + B F)   ->   (B^T g) . F >= rhs
// with h = sigma (eq. 15) or the radial form (sigma + 1)^(1/2n) - 1, g and Hh its gradient
// and Hessian at the tip (from fg::SuperEllipsoid: never reimplemented here).
// Units: p in m, v in m/s, drift in m/s^2, B in 1/kg, F in N; a1, a2 in 1/s.
//
// Sampled-data robustness (the filter runs at 1 kHz with F held over each period): the
// continuous-time guarantee needs psi2 >= 0 at every instant, not only at samples. Requiring
// psi2(x_k, F) >= margin_k, where margin_k bounds the change of psi2 over one period, keeps
// psi2 >= 0 over the whole period, and then the HOCBF argument (Definition 2) gives h >= 0
// between samples too. The filter estimates margin_k from the change of psi2 over the last
// period under the held force (see filter.hpp); it is an estimate, checked by the property test.
#pragma once
#include <Eigen/Core>

#include "geometry/superellipsoid.hpp"
#include "safety/robot.hpp"

namespace fg {

enum class BarrierForm { sigma, radial };

struct BarrierOptions {
  BarrierForm form = BarrierForm::radial;  // sigma: eq. 15 literally (slow near thin plates: docs/guidance.md)
  double alpha1 = 15.0;  // 1/s, class-K gains of eq. 21 (linear)
  double alpha2 = 15.0;  // 1/s
};

// The row a.F >= rhs, and the barrier values at the tip.
struct BarrierRow {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  // B^T g  (1/(kg m) for h = sigma)
  double rhs = 0.0;                             // margin - v^T Hh v - g.drift - (a1+a2) hd - a1 a2 h
  double h = 0.0;                               // barrier value
  double hd = 0.0;                              // dh/dt
  double psi2_free = 0.0;                       // psi2 at F = 0 (so psi2(F) = psi2_free + a.F)
};

BarrierRow barrier_row(const SuperEllipsoid& se, const TipState& tip, double margin,
                       const BarrierOptions& opt = {},
                       Eigen::Vector3d* g_out = nullptr, Eigen::Matrix3d* H_out = nullptr);

// The clearance set for a tool of radius `clearance` (m): the super-ellipsoid with every
// semi-axis scaled by (1 + clearance / s_min). Conservative for every n >= 1: the gauge
// g(q) = ||q / s||_2n satisfies |g(q1) - g(q2)| <= ||(q1 - q2) / s||_2n <= ||q1 - q2||_2 / s_min,
// so g >= 1 + clearance/s_min implies every point within `clearance` is outside the original.
// (Growing each semi-axis by `clearance` is NOT conservative, even for an ellipsoid: the
// tests show a point at distance < clearance outside that set.) clearance = 0: unchanged.
SuperEllipsoid clearance_superellipsoid(const SuperEllipsoid& se, double clearance);

// A set holding every point within `clearance` c (m) of the super-ellipsoid, less conservative
// for thin plates than clearance_superellipsoid: the smaller-volume of that one and the mixed
// growth, semi-axes (s_i + c) k with k = (1 + theta_max - theta_min)^(1/2n), theta_i = s_i / (s_i + c),
// the same n, centre and rotation. Proof (n >= 1): a point within c is x = y + d with
// sum (|y_i| / s_i)^2n <= 1 and |d| <= c. Per axis, |x_i| / (s_i + c) <= theta_i u_i + (1 - theta_i) w_i
// with u_i = |y_i| / s_i and w_i = |d_i| / c. That is a convex combination, so its 2n-th power is
// <= theta_i u_i^2n + (1 - theta_i) w_i^2n, and sum w_i^2n <= sum w_i^2 <= 1 (w_i <= 1, 2n >= 2).
// Summed over the axes this is <= theta_max + (1 - theta_min) = k^2n. (The earlier box growth,
// factor 3^(1/2n), also holds, but k < 2^(1/2n) < 3^(1/2n) always.) For the paper's plates
// (s_min ~ 2 mm, n = 4) and a 4 mm tool the long axes grow by ~12% instead of ~175% (gauge) or
// ~20% (box). clearance = 0: unchanged.
SuperEllipsoid offset_superellipsoid(const SuperEllipsoid& se, double clearance);

// The rounding resolution of sigma at p: a bound on |computed sigma(p) - exact sigma(p)| in
// double precision, so a computed sigma in [-tol, 0) is "on the surface", not inside it.
// Derivation: q = R^T (p - center) carries an absolute error of a few eps (|p|_inf + |c|_inf)
// per component, which moves sigma by at most that times ||grad_q sigma||_1 <= sqrt(3) ||grad||_2;
// the powers and the sum add a few eps relative to the level. Hence
//   tol = 8 eps (sqrt(3) ||grad sigma(p)||_2 (|p|_inf + |center|_inf) + level(p)),
// with a safety factor of about 2 over the error count (a worst case: on random surface points
// the actual error stays below 1% of it, filter_test). For a 2 mm thick plate near
// [0.5, 0, 0.3] m (n = 2) this is about 6e-12: the sigma of a point one ulp of its coordinates
// off the surface. (Rounding is all it absorbs: a tip 1 nm inside that plate gives sigma ~ -2e-6.)
double sigma_tolerance(const SuperEllipsoid& se, const Eigen::Vector3d& p);

}  // namespace fg

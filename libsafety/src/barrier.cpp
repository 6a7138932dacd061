#include "safety/barrier.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace fg {

BarrierRow barrier_row(const SuperEllipsoid& se, const TipState& tip, double margin,
                       const BarrierOptions& opt, Eigen::Vector3d* g_out, Eigen::Matrix3d* H_out) {
  const Eigen::Vector3d& p = tip.position;
  const Eigen::Vector3d& v = tip.velocity;
  double h;
  Eigen::Vector3d g;
  Eigen::Matrix3d Hh;
  if (opt.form == BarrierForm::sigma) {
    se.sigma_derivatives(p, h, g, Hh);  // geometry/superellipsoid.hpp
  } else {
    se.radial_derivatives(p, h, g, Hh);  // geometry/superellipsoid.hpp
  }
  BarrierRow r;
  r.h = h;
  r.hd = g.dot(v);
  const double a12 = opt.alpha1 + opt.alpha2, a1a2 = opt.alpha1 * opt.alpha2;
  r.psi2_free = v.dot(Hh * v) + g.dot(tip.drift) + a12 * r.hd + a1a2 * h;  // eq. 21 at F = 0
  r.a = tip.B.transpose() * g;
  r.rhs = margin - r.psi2_free;
  if (g_out) *g_out = g;
  if (H_out) *H_out = Hh;
  return r;
}

double sigma_tolerance(const SuperEllipsoid& se, const Eigen::Vector3d& p) {
  constexpr double eps = std::numeric_limits<double>::epsilon();
  const double scale = p.cwiseAbs().maxCoeff() + se.center.cwiseAbs().maxCoeff();
  return 8.0 * eps * (std::sqrt(3.0) * se.gradient(p).norm() * scale + se.level(p));
}

SuperEllipsoid clearance_superellipsoid(const SuperEllipsoid& se, double clearance) {
  if (!(clearance >= 0.0) || !std::isfinite(clearance))
    throw std::invalid_argument("clearance_superellipsoid: clearance must be finite and >= 0");
  SuperEllipsoid out = se;
  out.semi_axes *= 1.0 + clearance / se.semi_axes.minCoeff();
  return out;
}

SuperEllipsoid offset_superellipsoid(const SuperEllipsoid& se, double clearance) {
  const SuperEllipsoid gauge = clearance_superellipsoid(se, clearance);  // checks the argument
  if (clearance == 0.0) return gauge;
  // The mixed growth (barrier.hpp): (s_i + c) (1 + theta_max - theta_min)^(1/2n), theta_i = s_i / (s_i + c).
  const Eigen::Array3d theta = se.semi_axes.array() / (se.semi_axes.array() + clearance);
  SuperEllipsoid mixed = se;
  mixed.semi_axes = (se.semi_axes.array() + clearance) *
                    std::pow(1.0 + theta.maxCoeff() - theta.minCoeff(), 1.0 / (2.0 * se.exponent));
  return mixed.semi_axes.prod() < gauge.semi_axes.prod() ? mixed : gauge;
}

}  // namespace fg

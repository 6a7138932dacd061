#include "safety/franka_integrate.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace fg {

void franka_integrate(const FrankaModel& model, FrankaState& s, Vector7d& q, Vector7d& dq, const Vector7d& tau,
                      double dt, const FrankaIntegrateOptions& opt, const Vector7d* ddq0) {
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    throw std::invalid_argument("franka_integrate: dt must be positive and finite, got " + std::to_string(dt));
  }
  if (opt.substeps < 1) {
    throw std::invalid_argument("franka_integrate: substeps must be >= 1, got " + std::to_string(opt.substeps));
  }
  auto accel = [&](const Vector7d& qa, const Vector7d& va) -> Vector7d {
    if (opt.friction) return franka_forward_dynamics(model, qa, va, tau - model.friction(va), s);
    return franka_forward_dynamics(model, qa, va, tau, s);
  };
  const double h = dt / opt.substeps;
  for (int k = 0; k < opt.substeps; ++k) {
    const Vector7d a1 = (k == 0 && ddq0 != nullptr) ? *ddq0 : accel(q, dq);
    const Vector7d v1 = dq;
    const Vector7d v2 = dq + 0.5 * h * a1;
    const Vector7d a2 = accel(q + 0.5 * h * v1, v2);
    const Vector7d v3 = dq + 0.5 * h * a2;
    const Vector7d a3 = accel(q + 0.5 * h * v2, v3);
    const Vector7d v4 = dq + h * a3;
    const Vector7d a4 = accel(q + h * v3, v4);
    q += h / 6.0 * (v1 + 2.0 * v2 + 2.0 * v3 + v4);
    dq += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
  }
}

}  // namespace fg

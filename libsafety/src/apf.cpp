#include "safety/apf.hpp"

#include <algorithm>

namespace fg {

Eigen::Vector3d apf_repulsion(const std::vector<SuperEllipsoid>& envelope, const Eigen::Vector3d& p,
                              const ApfOptions& opt) {
  Eigen::Vector3d F = Eigen::Vector3d::Zero();
  for (const auto& se : envelope) {
    const double smin = se.semi_axes.minCoeff();
    const double rho = std::max(smin * se.radial(p), opt.rho_min);  // m, <= Euclidean distance
    if (rho >= opt.rho0) continue;
    const Eigen::Vector3d g = smin * se.radial_gradient(p);
    if (g.squaredNorm() == 0.0) continue;
    F += opt.gain * (1.0 / rho - 1.0 / opt.rho0) / (rho * rho) * g;
  }
  return F;
}

}  // namespace fg

// Khatib's artificial potential field repulsion (the APF baseline of issue 5): for each
// super-ellipsoid with distance-like rho = radial(p) (the Minkowski gauge minus 1, so rho = 0 on
// the surface; dimensionless, about distance / size) inside the influence range rho < rho0:
//   F_rep = k (1/rho - 1/rho0) (1/rho^2) grad rho          (N, base frame)
// and 0 outside. rho <= rho_min is clamped to rho_min (inside or on the surface). No QP and no
// guarantee: the attraction is the PD force of eq. 20, added by the filter.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "envelope/superellipsoid.hpp"

namespace fg {

struct ApfOptions {
  double gain = 2e-4;     // k, N (scales the 1/rho^2 growth)
  double rho0 = 0.5;      // influence range in radial units (0.5 = half the size outside)
  double rho_min = 1e-3;  // clamp near the surface
};

Eigen::Vector3d apf_repulsion(const std::vector<SuperEllipsoid>& envelope, const Eigen::Vector3d& p,
                              const ApfOptions& opt = {});

}  // namespace fg

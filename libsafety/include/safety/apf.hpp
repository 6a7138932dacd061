// Khatib's artificial potential field repulsion (the APF baseline): for each
// super-ellipsoid, with the distance-like rho = s_min radial(p) in metres (s_min the shortest
// semi-axis; radial = Minkowski gauge - 1, so rho = 0 on the surface, and rho is a lower bound
// of the Euclidean distance by the gauge's Lipschitz bound, barrier.hpp), inside the influence
// range rho < rho0:
//   F_rep = k (1/rho - 1/rho0) (1/rho^2) grad rho          (N, base frame; k in N m^2)
// and 0 outside. rho <= rho_min is clamped to rho_min (inside or on the surface). No QP and no
// guarantee: the attraction is the PD force of eq. 20, added by the filter.
// (The first round used rho = radial itself: on a thin plate (s_min 4 mm) rho0 = 0.5 then
// reached 2 mm off the faces, and APF ran straight into every plate of the paper scene.)
#pragma once
#include <Eigen/Core>
#include <vector>

#include "geometry/superellipsoid.hpp"

namespace fg {

struct ApfOptions {
  double gain = 5e-5;     // k, N m^2 (40 N at 1 cm with rho0 = 5 cm)
  double rho0 = 0.05;     // m, influence range
  double rho_min = 1e-4;  // m, clamp near the surface
};

Eigen::Vector3d apf_repulsion(const std::vector<SuperEllipsoid>& envelope, const Eigen::Vector3d& p,
                              const ApfOptions& opt = {});

}  // namespace fg

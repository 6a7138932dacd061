// Nominal PD tracking force of eq. 20: F_no = K (p_r - p_s) + D (v_r - v_s).
// Positions in metres, velocities in m/s, base frame; K in N/m, D in N s/m (isotropic, the
// paper's stiffness and damping matrices taken as K I and D I).
#pragma once
#include <Eigen/Core>

namespace fg {

struct NominalOptions {
  double stiffness = 400.0;  // K, N/m
  double damping = 40.0;     // D, N s/m (critical for a 1 kg point mass at K = 400)
};

inline Eigen::Vector3d nominal_force(const Eigen::Vector3d& p_ref, const Eigen::Vector3d& v_ref,
                                     const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                                     const NominalOptions& opt = {}) {
  return opt.stiffness * (p_ref - p) + opt.damping * (v_ref - v);  // eq. 20
}

}  // namespace fg

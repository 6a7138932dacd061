// The Franka's joint limits (panda.md 3) as rows on the filter's decision u (the joint torque),
// from the affine model at the current state:
//   ddq(u) = ddq0 + Bq u  (rad/s^2),   tau(u) = tau0 + Bt u  (N m),
// both held over the coming period (for u = tau: Bq = M^-1, ddq0 = -M^-1 (C dq + g + tau_f),
// Bt = I, tau0 = 0). Per joint i and sign sgn = +-1 (rows a . u >= b):
//   position, relative degree 2 (HOCBF, eqs. 2-4): h = sgn (q_i - limit_i) with the limit moved
//     inward by position_margin; hdd + (b1 + b2) hd + b1 b2 h >= 0
//   velocity, relative degree 1 (CBF): h = dq_lim_i - sgn dq_i; hd + velocity_gain h >= 0
//   torque box: sgn tau_i(F) <= tau_lim_i
//   torque rate: sgn (tau_i(F) - tau_prev_i) <= dtau_lim_i   (per period; tau_prev = the torque
//     applied over the last period, g(q0) before the first)
//   acceleration box: sgn ddq_i(F) <= ddq_lim_i
//   jerk: sgn (ddq_i(F) - ddq_prev_i) <= jerk_lim_i dt   (ddq_prev: the model's ddq at the start
//     of the last period, 0 before the first: the arm starts at rest)
// The *_lim are panda.md's limits scaled by (1 - fraction) (velocity: libfranka 0.8.0's
// rate-limiter value dq_max - 1e-3 - 3 dt ddq_max, times (1 - fraction)). The fractions keep
// the finite differences of the sampled trajectory, which see period averages, inside the
// full limits.
#pragma once
#include <Eigen/Core>

#include "safety/constraint_rows.hpp"
#include "safety/franka_model.hpp"

namespace fg {

struct JointLimitOptions {
  bool enabled = true;
  double position_margin = 0.02;   // rad kept from q_min / q_max
  double position_alpha1 = 2.5;    // 1/s: b1, b2; small enough to brake at ddq_lim from dq_lim
  double position_alpha2 = 2.5;
  double velocity_gain = 50.0;     // 1/s
  double velocity_fraction = 0.05; // of libfranka's reduced velocity limit
  double torque_fraction = 0.05;
  double dtau_fraction = 0.2;
  double ddq_fraction = 0.2;
  double jerk_fraction = 0.3;
};

struct JointAffineModel {
  Vector7d q = Vector7d::Zero(), dq = Vector7d::Zero();   // rad, rad/s
  Vector7d ddq0 = Vector7d::Zero(), tau0 = Vector7d::Zero();
  Matrix7d Bq = Matrix7d::Zero();  // rad/s^2 per unit of u
  Matrix7d Bt = Matrix7d::Zero();  // N m per unit of u
};

// Appends the 6 x 7 x 2 = 84 rows above to `rows` (nothing when !opt.enabled). dt: control
// period (s, > 0). Throws std::invalid_argument for dt <= 0.
void append_joint_limit_rows(const FrankaModel& model, const JointAffineModel& m, const Vector7d& tau_prev,
                             const Vector7d& ddq_prev, double dt, const JointLimitOptions& opt,
                             ConstraintRows& rows);

// The limits the rows keep (after the fractions), for reports and tests.
struct JointLimitTargets {
  Vector7d dq, tau, dtau, ddq, jerk;  // rad/s, N m, N m per period, rad/s^2, rad/s^3
};
JointLimitTargets joint_limit_targets(const FrankaModel& model, double dt, const JointLimitOptions& opt);

// panda.md 3's jerk limit qdddot_max (rad/s^3; not in panda.json).
Vector7d franka_jerk_max();
// panda.md 3's taudot_max (N m / s).
Vector7d franka_taudot_max();

}  // namespace fg

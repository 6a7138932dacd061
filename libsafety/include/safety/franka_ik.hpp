// Inverse kinematics of the tool tip with a fixed tool orientation (KDL's Levenberg-Marquardt
// solver, ChainIkSolverPos_LMA), seeded at the ready pose so that the answer stays near it.
#pragma once
#include <Eigen/Core>

#include "safety/franka_model.hpp"

namespace fg {

struct FrankaIkOptions {
  // Desired tool-tip orientation, columns = tool axes in the base frame. Default (all zero):
  // the orientation at q_ready, i.e. tool z straight down, yaw as at q_ready.
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Zero();
  double position_tolerance = 1e-7;     // m, accepted FK error of the tip position
  double orientation_tolerance = 1e-7;  // rad, accepted FK error of the orientation
  int max_iterations = 1000;            // per seed
  // Tried before the standard seeds (q_ready, and q_ready turned toward the tip) when set: e.g.
  // the solution for a neighbouring point. A solution from it is returned only when ok (then
  // it proves the point reachable as well as any other seed would); else the standard seeds
  // decide, as without it.
  bool use_seed = false;
  Vector7d seed = Vector7d::Zero();
};

struct FrankaIkResult {
  enum class Status { ok, not_converged, joint_limits };
  Status status = Status::not_converged;
  Vector7d q = Vector7d::Zero();  // rad; the best candidate even when status != ok
  double position_error = 0.0;     // m, |FK(q) - tip|
  double orientation_error = 0.0;  // rad, angle between FK(q) and the desired orientation
};

// tip: desired tool-tip position, metres, base frame. Tries the seeds q_ready, then q_ready with
// joint 1 turned toward the target's azimuth; returns the first solution within tolerance and
// inside [q_min, q_max] (joint_limits if a converged one lies outside, not_converged else).
// Throws std::invalid_argument for a non-finite tip.
FrankaIkResult solve_franka_ik(const FrankaModel& model, const Eigen::Vector3d& tip,
                               const FrankaIkOptions& opt = {});

}  // namespace fg

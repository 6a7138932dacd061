// The simulated Franka Panda behind the fg::Robot interface: a Cartesian force F on the tool
// tip is mapped to joint torques by a fixed controller, the rigid-body dynamics are integrated
// (franka_integrate.hpp), and tip() gives the exact affine model of the CLOSED loop,
//   xdd = drift + B F   (base frame, m/s^2; F in N),
// at the current state, for the barrier conditions of eq. 21.
//
// Controller, evaluated once per step(F, dt) and held over dt (J = 6x7 tip Jacobian, J_p its
// position rows, J_o its orientation rows, everything at the current state):
//   tau      = J_p^T F + tau_ori + tau_null + C(q,dq) dq + g(q),  clamped to +-tau_max
//   tau_ori  = J_o^T (K_o e_o - D_o w)     orientation PD: e_o = rotation vector from the tool
//              orientation to the target (tool z down, yaw fixed at reset), w = J_o dq
//   tau_null = N^T (K_n (q_ready - q) - D_n dq),  N^T = I - J^T Lambda J M^-1,
//              Lambda = (J M^-1 J^T)^-1: the dynamically consistent null-space projector, so
//              posture control does not accelerate the tip (at the current state)
// Plant: M ddq = tau - C dq - g - tau_f(dq). Hence, with tau unclamped,
//   B     = J_p M^-1 J_p^T                                   (3x3, symmetric positive definite)
//   drift = J_p M^-1 (tau_ori + tau_null - tau_f(dq)) + dJ_p dq
// Clamping breaks the affine model; steps with a clamped torque are counted.
//
// decoupled_command (the filter's --tracking decoupled): operational-space inverse dynamics on
// the full 6-D task, A = J M^-1 J^T (= Lambda_6^-1), everything at the current state,
//   tau = J^T A^-1 (a - dJ dq) + tau_null + C dq + g,
//   a   = [ a_ref + B F ;  K_a e_o - D_a w ] + J M^-1 tau_f(dq)
// so that the tip's closed loop is xdd = a_ref + B F and the tool's w' = K_a e_o - D_a w: the
// position force F acts on the tracking error alone, as on eq. 20's point mass, and neither the
// orientation loop, the friction nor dJ dq pull the tip (the coupling a position-only inertia
// leaves in: libsafety/tests/franka_tracking_test.cpp). The orientation loop is an acceleration
// with its own gains (critically damped at 40 rad/s by default): the orientation PD's moment
// through the wrist's small inertia is a loop of about 200 rad/s, faster than the
// joints' rate limits follow. The friction is compensated in the task only (J M^-1 tau_f inside
// a): in the null space it still damps the arm's self-motion, which nothing else here does but
// the posture term. tau_null is unchanged and still does not accelerate the task. With F = 0,
// a_ref = 0 at rest it is command(0).
// Near a singularity A^-1 grows as 1/sigma^2 (sigma = J's smallest singular value) and the
// torque's rate limits cannot follow it (on a tilted impeller approach the loop wound up and the
// tip left the reference by decimetres): below decoupled_sigma_high, A^-1 is the damped
// (A + mu (1 - w) I)^-1, mu = decoupled_damping, w = smoothstep from decoupled_sigma_low (w = 0)
// to decoupled_sigma_high (w = 1). The damping bounds the torque in the singular direction and
// keeps the feed-forward and the task's friction compensation in the others (blending back into
// command(F) instead left the tip creeping against the joints' friction, mm off a rest point for
// seconds, where a reference came to rest near a singularity).
#pragma once
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <memory>
#include <string>

#include "safety/franka_integrate.hpp"
#include "safety/franka_model.hpp"
#include "safety/franka_state.hpp"
#include "safety/robot.hpp"

namespace fg {

struct FrankaRobotOptions {
  FrankaModelOptions model;              // tool offset (default 0.10 m along flange z) and mass
  double orientation_stiffness = 200.0;  // K_o, N m/rad
  double orientation_damping = 2.0;      // D_o, N m s/rad
  double posture_stiffness = 5.0;        // K_n, N m/rad toward q_ready (null space only)
  double posture_damping = 1.0;          // D_n, N m s/rad (null space only)
  bool friction = true;                  // joint friction in the plant (and in the drift)
  int substeps = 1;                      // RK4 substeps per step()
  // Orientation and posture terms ramped on by the quintic 10u^3 - 15u^4 + 6u^5,
  // u = t / gain_ramp_time (t = time since reset), so that the first torque is g(q0) (the
  // gravity-compensating torque the arm holds at rest) and the torque and its rate have no step
  // at t = 0. 0: off (full gains at once).
  double gain_ramp_time = 0.0;  // s
  // decoupled_command's orientation loop, as an angular acceleration (see above): 1/s^2, 1/s.
  double decoupled_orientation_stiffness = 1600.0, decoupled_orientation_damping = 80.0;
  // decoupled_command's damping by J's smallest singular value (see above; J's position rows in m).
  double decoupled_sigma_low = 0.05, decoupled_sigma_high = 0.10;
  double decoupled_damping = 0.02;  // mu, in A's units (1/kg and 1/(kg m^2))
};

// Smallest distance to each joint limit over the 7 joints (negative = violated), and which joint.
struct FrankaLimitMargins {
  double position = 0.0;  // rad: min_i min(q_i - q_min_i, q_max_i - q_i)
  double velocity = 0.0;  // rad/s: min_i dq_max_i - |dq_i|
  double torque = 0.0;    // N m: min_i tau_max_i - |tau_i| of the last UNCLAMPED command
  int position_joint = 0, velocity_joint = 0, torque_joint = 0;  // 0-based
};

class FrankaRobot : public Robot {
 public:
  // Throws std::invalid_argument for negative gains or substeps < 1.
  explicit FrankaRobot(const FrankaRobotOptions& opt = {});
  ~FrankaRobot() override;

  std::string name() const override { return "franka"; }
  // IK of `tip` (m, base frame) with the tool vertical, seeded at q_ready (solve_franka_ik);
  // at rest. Throws InputError "unreachable start point [x, y, z]: ..." when IK does not
  // converge or the solution breaks a joint limit. The orientation target becomes the
  // q_ready tool orientation.
  void reset(const Eigen::Vector3d& tip) override;
  // The same with the tool at `rotation` (columns: tool axes in the base frame; the target too).
  void reset(const Eigen::Vector3d& tip, const Eigen::Matrix3d& rotation);
  // A new orientation target for the controller's orientation PD (rotation as above), from now on.
  void set_orientation_target(const Eigen::Matrix3d& rotation);
  // The null-space posture target (rad; q_ready unless set), from now on.
  void set_posture_target(const Vector7d& q);
  const TipState& tip() const override { return tip_; }
  // Applies F (N, base frame) for dt seconds (dt > 0; 1e-3 for the Franka's 1 kHz loop).
  // Throws std::invalid_argument for non-finite F or bad dt.
  void step(const Eigen::Vector3d& F, double dt) override;
  JointVector q() const override { return state_.q; }
  JointVector dq() const override { return state_.dq; }
  JointVector tau() const override { return tau_; }  // last commanded (clamped) torque

  // Places the arm at an arbitrary joint state (rad, rad/s) without IK; the orientation target
  // is the current tool orientation. For tests and studies.
  void set_state(const Vector7d& q, const Vector7d& dq);
  // The torque step(F, .) would command now, before clamping.
  Vector7d command(const Eigen::Vector3d& F) const;
  // The decoupled tracking torque above for the task-space force F (N) and the reference's
  // acceleration a_ref (m/s^2, base frame), before clamping, damped near singularities.
  Vector7d decoupled_command(const Eigen::Vector3d& F, const Eigen::Vector3d& a_ref) const;
  // The weight w above at the current state (1: undamped, 0: damped by decoupled_damping).
  double decoupled_weight() const;
  FrankaLimitMargins margins() const;
  long clamped_steps() const { return clamped_steps_; }  // steps with any |tau_i| > tau_max_i
  bool last_step_clamped() const { return last_clamped_; }
  // Wall time (s) of the last apply_torque's integration of the rigid-body dynamics: the
  // simulated plant, which a real robot replaces (the model refresh after it is the controller's).
  double last_integrate_seconds() const { return last_integrate_seconds_; }
  const FrankaModel& model() const { return model_; }
  const FrankaState& state() const { return state_; }
  const Matrix7d& mass_inverse() const { return Minv_; }  // M^-1 at the current state (exactly symmetric)
  const Eigen::Matrix3d& orientation_target() const { return R_target_; }
  // The closed loop's affine joint model at the current state (see above):
  //   ddq(F) = ddq_free() + ddq_per_force() F   (rad/s^2),  tau(F) = tau_task() + J_p^T F  (N m).
  const Vector7d& ddq_free() const { return ddq_free_; }
  const Eigen::Matrix<double, 7, 3>& ddq_per_force() const { return Minv_JpT_; }
  const Vector7d& tau_task() const { return tau_task_; }
  double time() const { return time_; }  // s since reset / set_state
  const FrankaRobotOptions& options() const { return opt_; }
  // The plant's torque bias at the current state, C dq + g + tau_f(dq) (N m): the plant is
  // M ddq = tau - plant_bias().
  Vector7d plant_bias() const;
  // Applies the joint torque tau (N m) for dt seconds instead of the controller's map (the
  // filter's torque QP); clamped to +-tau_max (counted in clamped_steps) and integrated as step().
  void apply_torque(const Vector7d& tau, double dt);

 private:
  void refresh();  // recomputes state_, the controller terms and tip_

  FrankaRobotOptions opt_;
  FrankaModel model_;
  FrankaState state_;
  FrankaState scratch_;
  Eigen::Matrix3d R_target_ = Eigen::Matrix3d::Identity();
  Vector7d posture_target_ = Vector7d::Zero();
  Vector7d tau_ = Vector7d::Zero();
  Vector7d tau_unclamped_ = Vector7d::Zero();
  Vector7d tau_task_ = Vector7d::Zero();  // tau_ori + tau_null + C dq + g at the current state
  Vector7d tau_null_ = Vector7d::Zero();
  Eigen::Vector3d a_ori_ = Eigen::Vector3d::Zero();  // decoupled_command's angular acceleration (ramped)
  Eigen::Matrix<double, 6, 6> A_ = Eigen::Matrix<double, 6, 6>::Identity();  // J M^-1 J^T
  Eigen::LDLT<Eigen::Matrix<double, 6, 6>> A_ldlt_;
  Vector7d ddq_free_ = Vector7d::Zero();  // M^-1 (tau_ori + tau_null - tau_f)
  Eigen::Matrix<double, 7, 3> Minv_JpT_ = Eigen::Matrix<double, 7, 3>::Zero();  // M^-1 J_p^T
  Eigen::LLT<Matrix7d> llt_;                                                    // of M at the current state
  Matrix7d Minv_ = Matrix7d::Identity();                                        // M^-1 from llt_
  TipState tip_;
  long clamped_steps_ = 0;
  bool last_clamped_ = false;
  double last_integrate_seconds_ = 0.0;
  double time_ = 0.0;
};

// The tool orientation R0 turned by the smallest rotation that takes its z axis (flange to tip)
// to `axis` (unit, base frame): the tool's yaw about its axis changes as little as possible.
// Antiparallel axes: the half turn about R0's x axis.
Eigen::Matrix3d rotation_with_tool_axis(const Eigen::Matrix3d& R0, const Eigen::Vector3d& axis);

}  // namespace fg

// Private to libsafety: the Franka's controller (controller.hpp). The decision is the joint torque tau held
// over the period (not the tip force): one QP with every row on tau,
//   minimise 1/2 (tau - tau_nom)^T M^-1 (tau - tau_nom)     (Gauss's principle: the smallest
//                                                            change of acceleration, in the
//                                                            kinetic-energy metric)
//   tau_nom = J_p^T F'_no + tau_task  (the controller of franka_robot.hpp on the nominal force)
//   s.t. the tip rows of eq. 21 (one per super-ellipsoid), the speed row, the whole-body rows
//        (whole_body_rows.hpp), the joint-limit rows (joint_limit_rows.hpp; the torque box);
//        the tip and body rows' margins from one BarrierRowBuilder (ids: super-ellipsoid i for the
//        tip, then super-ellipsoids + pair).
// Without an active row tau = tau_nom: the tip sees F'_no exactly as in the force QP (eq. 21).
// Rows in acceleration form are mapped to tau through ddq = M^-1 (tau - C dq - g - tau_f).
// Infeasible: the relaxed QP with one slack on every row but the torque box (always
// feasible), counted and reported as infeasible, never silent.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "safety/barrier_row_builder.hpp"
#include "safety/constraint_rows.hpp"
#include "safety/controller.hpp"
#include "safety/filter.hpp"
#include "safety/franka_bodies.hpp"
#include "safety/franka_robot.hpp"
#include "safety/joint_limit_rows.hpp"
#include "safety/qp.hpp"
#include "safety/whole_body_rows.hpp"

namespace fg {

// Every reference row within the IK's reach (solve_franka_ik, tool vertical, seeded near the
// ready pose): at most 400 rows evenly spread, plus the last. InputError "<name>: row k: ...".
// start_rotation: the tool orientation at the first row; a row with a tool axis is checked at
// rotation_with_tool_axis(start_rotation, its axis), others at start_rotation.
void check_reference_reachable(const FrankaModel& model, const Reference& ref, const std::string& name,
                               const Eigen::Matrix3d& start_rotation);

struct FrankaStep {
  Vector7d tau = Vector7d::Zero();  // N m, to apply over the period
  bool infeasible = false;
  QpStatus status = QpStatus::optimal;  // of the first QP
  std::string reason;                   // when infeasible: the conflicting rows
  double slack = 0.0;
};

class FrankaTorqueQp {
 public:
  // After robot.reset(): checks that no body starts inside a barrier set (InputError naming
  // the body) and records the torque the arm holds before t0 (g(q0)). tip_sets: the tip's
  // barrier sets (clearance-grown envelope).
  FrankaTorqueQp(const std::vector<SuperEllipsoid>& envelope, const std::vector<SuperEllipsoid>& tip_sets,
                   FrankaRobot& robot, const FilterOptions& opt, double clearance, const std::string& name);
  // At the start of each step: the link frames of the current state.
  void begin_step();
  // The QP above at the current state for the nominal force Fn (N); remembers what the next
  // step's margins and rate rows need.
  FrankaStep solve(const Eigen::Vector3d& Fn, const FilterOptions& opt, double dt);
  const WholeBodyRows* whole_body() const { return wb_.get(); }
  const Vector7d& tau_before() const { return tau_before_; }

 private:
  void build_rows(const Eigen::Vector3d& v_tip, const FilterOptions& opt, double dt);
  std::string row_name(int r) const;

  FrankaRobot& robot_;
  const std::vector<SuperEllipsoid>& tip_sets_;
  std::unique_ptr<WholeBodyRows> wb_;
  FrankaFrames frames_;
  Vector7d tau_prev_ = Vector7d::Zero(), ddq_prev_ = Vector7d::Zero(), tau_before_ = Vector7d::Zero();
  // the affine model of the step: ddq = ddq0_ + Minv_ tau
  Matrix7d Minv_ = Matrix7d::Identity();
  Vector7d ddq0_ = Vector7d::Zero();
  ConstraintRows rows_;
  BarrierRowBuilder<7> barrier_rows_;
  Eigen::MatrixXd H_, A_, Hr_, Ar_;
  Eigen::VectorXd f_, b_, fr_, br_;
  QpWorkspace ws_, wsr_;
  QpResult qr_, qrr_;
};

// The Franka's Controller: the torque QP above for fg-hocbf and hocbf; for apf the task-space
// controller's torque (FrankaRobot::command) for clamp(F_no + F_rep).
class FrankaController : public Controller {
 public:
  // After robot.reset(): see FrankaTorqueQp; fills res's limits, body names and tau_before.
  FrankaController(FrankaRobot& robot, const std::vector<SuperEllipsoid>& envelope,
                   const std::vector<SuperEllipsoid>& barrier_sets, const FilterOptions& opt, double clearance,
                   const std::string& name, FilterResult& res);
  void begin_step(long k, double t, FilterResult& res) override;
  void set_tool_axis(const Eigen::Vector3d& axis) override;
  ControlCommand command(const ControlInput& in) override;
  JointVector recorded_torque(const ControlCommand& c) const override;
  double apply(const ControlCommand& c, double dt) override;
  bool slews_guidance() const override { return true; }
  std::vector<PlanBody> plan_bodies(const FilterOptions& opt) const override;
  std::unique_ptr<BodyVerifier> body_verifier(const std::vector<SuperEllipsoid>& envelope, const FilterOptions& opt,
                                              double clearance) const override;
  void finish(FilterResult& res) const override;

 private:
  FrankaRobot& robot_;
  const std::vector<SuperEllipsoid>& envelope_;
  const FilterOptions& opt_;
  double dt_;
  Eigen::Matrix3d start_rotation_;
  FrankaTorqueQp qp_;
};

}  // namespace fg

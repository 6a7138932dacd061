// Private to libsafety: the Franka's controller (controller.hpp). The decision is the joint torque tau held
// over the period (not the tip force): one QP with every row on tau,
//   minimise 1/2 (tau - tau_nom)^T M^-1 (tau - tau_nom)     (Gauss's principle: the smallest
//                                                            change of acceleration, in the
//                                                            kinetic-energy metric)
//   tau_nom = J_p^T F'_no + tau_task  (the controller of franka_robot.hpp on the nominal force;
//             FrankaRobot::decoupled_command with --tracking decoupled)
//   s.t. the tip rows of eq. 21 (one per super-ellipsoid), the speed row, the whole-body rows
//        (whole_body_rows.hpp), the joint-limit rows (joint_limit_rows.hpp; the torque box);
//        the tip and body rows' margins from one BarrierRowBuilder (ids: super-ellipsoid i for the
//        tip, then super-ellipsoids + pair).
// Without an active row tau = tau_nom: the tip sees F'_no exactly as in the force QP (eq. 21).
// Rows in acceleration form are mapped to tau through ddq = M^-1 (tau - C dq - g - tau_f).
// Infeasible: a relaxed QP, one slack s >= 0 (weight slack_penalty) on a tier of rows, the tiers
// tried in order until one is feasible:
//   1: the barrier rows (tip, body) and the speed row; every joint-limit row hard;
//   2: also the q and dq rows (CBFs with margins); tau, dtau, ddq and jerk hard;
//   3: every row but the torque box (always feasible).
// The physical rate and effort limits are relaxed last: breaking one is a certain reflex stop of
// the real arm, a relaxed barrier row a possible contact that the verdict then measures. Every
// row the chosen relaxation violates is returned (FrankaStep::relaxed), counted as infeasible,
// never silent.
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
  int tier = 0;  // the relaxation tier used (0: none)
  // The rows the relaxed solution violates (t left 0), by how much (unit-scaled rows, N m).
  std::vector<RowRelaxation> relaxed;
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
  // The QP above at the current state for the nominal torque tau_nom (N m; FrankaController's
  // nominal_torque); remembers what the next step's margins and rate rows need.
  FrankaStep solve(const Vector7d& tau_nom, const FilterOptions& opt, double dt);
  // apf: the joint-limit rows alone on the torque tau_nom (the task-space controller's torque
  // for apf's force): tau_nom itself when it keeps every row, else the QP above on those rows.
  FrankaStep solve_limits(const Vector7d& tau_nom, const FilterOptions& opt, double dt);
  const WholeBodyRows* whole_body() const { return wb_.get(); }
  const Vector7d& tau_before() const { return tau_before_; }

 private:
  void build_rows(const Eigen::Vector3d& v_tip, const FilterOptions& opt, double dt, bool barriers);
  FrankaStep solve_rows(const Vector7d& tau_nom);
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
// controller's torque (FrankaRobot::command) for clamp(F_no + F_rep), through the joint-limit
// rows (FrankaTorqueQp::solve_limits; as it is with --no-joint-limits).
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
  void record(const FrankaStep& st, double t, ControlCommand& c);
  // The nominal torque for the task-space force F (FilterOptions::tracking).
  Vector7d nominal_torque(const Eigen::Vector3d& F, const ControlInput& in) const;

  FrankaRobot& robot_;
  const std::vector<SuperEllipsoid>& envelope_;
  const FilterOptions& opt_;
  double dt_;
  Eigen::Matrix3d start_rotation_;
  FrankaTorqueQp qp_;
  std::vector<RowRelaxation> relaxations_;  // the first FilterResult::kMaxRelaxationsListed
  long relaxed_rows_ = 0;
  double relaxed_max_[4] = {0.0, 0.0, 0.0, 0.0};
};

}  // namespace fg

// Private to filter.cpp: the Franka's part of one filter step - whole-body rows and joint-limit
// rows (whole_body_rows.hpp, joint_limit_rows.hpp), the whole-body check of each sample, and
// the state both need between steps (previous torque and acceleration, for the rate rows).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "safety/constraint_rows.hpp"
#include "safety/filter.hpp"
#include "safety/franka_bodies.hpp"
#include "safety/franka_robot.hpp"
#include "safety/joint_limit_rows.hpp"
#include "safety/whole_body_rows.hpp"

namespace fg {

// Every reference row within the IK's reach (solve_franka_ik, tool vertical, seeded near the
// ready pose): at most 400 rows evenly spread, plus the last. InputError "<name>: row k: ...".
void check_reference_reachable(const FrankaModel& model, const Reference& ref, const std::string& name);

class FrankaFilterSide {
 public:
  // After robot.reset(): checks that no body starts inside a barrier set (InputError naming
  // the body) and records the torque the arm holds before t0 (g(q0)).
  FrankaFilterSide(const std::vector<SuperEllipsoid>& envelope, FrankaRobot& robot, const FilterOptions& opt,
                   double clearance, const std::string& name);
  // At the start of each step: the link frames of the current state.
  void begin_step();
  // Whole-body figures of the current state into s (h_body_min, ...).
  // Also updates res's per-capsule minima and counts.
  void check(FilterSample& s, FilterResult& res) const;
  // The extra QP rows at the current state.
  void rows(const FilterOptions& opt, double dt, ConstraintRows& out);
  // After the QP: F is the force applied over the coming period.
  void commit(const ConstraintRows& rows, const Eigen::Vector3d& F);
  // Upper bound on how many rows rows() appends.
  int max_rows() const;
  std::string row_name(RowKind k, int index) const;
  const WholeBodyRows* whole_body() const { return wb_.get(); }
  const Vector7d& tau_before() const { return tau_before_; }

 private:
  FrankaRobot& robot_;
  std::unique_ptr<WholeBodyRows> wb_;
  FrankaFrames frames_;
  Vector7d tau_prev_ = Vector7d::Zero(), ddq_prev_ = Vector7d::Zero(), tau_before_ = Vector7d::Zero();
};

}  // namespace fg

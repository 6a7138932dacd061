// The safety filter's controller: given the robot's state and the nominal of one control period,
// it returns the command held over the period; the plant (the robot) then applies it.
//
// Two implementations behind one interface (make_controller):
//  - the point robot: the decision is the tip force F (N). fg-hocbf and hocbf solve the force QP
//    of eq. 21 (one row per super-ellipsoid, the speed row, the box |F_i| <= force_limit); apf
//    applies clamp(F_no + F_rep) without a QP;
//  - the Franka: the decision is the joint torque tau (N m). fg-hocbf and hocbf solve one torque QP
//    (src/franka_controller.hpp: the tip rows, the speed row, the whole-body rows, the joint-limit rows);
//    apf maps clamp(F_no + F_rep) through the Franka's task-space controller, then through the
//    joint-limit rows alone (the torque itself when it keeps them).
// The loop (run_filter, filter.cpp) is the same for both: begin_step, command, apply.
#pragma once
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "geometry/superellipsoid.hpp"
#include "safety/filter.hpp"
#include "safety/franka_model.hpp"
#include "safety/guidance_plan.hpp"
#include "safety/qp.hpp"
#include "safety/robot.hpp"

namespace fg {

class BodyVerifier;

// What the controller decided for one period.
struct ControlCommand {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  // N: the tip force applied (point robot, apf);
                                                    // on the Franka's torque QP the nominal F'_no
  Vector7d torque = Vector7d::Zero();               // N m: the joint torque applied (Franka)
  bool solved_qp = false;                           // a QP was solved for this period
  double qp_seconds = 0.0;                          // its wall time (timing only)
  QpStatus status = QpStatus::optimal;              // of the first QP
  bool infeasible = false;                          // the relaxed QP was used
  std::string reason;                               // when infeasible: the conflicting rows
};

// The nominal of one period, at the sample's state.
struct ControlInput {
  double t = 0.0;                                   // s
  Eigen::Vector3d nominal_tracking = Eigen::Vector3d::Zero();  // F_no of eq. 20 (N)
  Eigen::Vector3d nominal = Eigen::Vector3d::Zero();           // F'_no: F_no plus the guidance (N)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();          // tip (m), for apf's repulsion
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();      // the reference's (m/s^2), Tracking::decoupled
};

class Controller {
 public:
  virtual ~Controller() = default;
  // Start of period k at time t (s), before the sample is recorded: state-dependent set-up, and
  // the run's joint-limit margins in res (robots with joints).
  virtual void begin_step(long k, double t, FilterResult& res) = 0;
  // The tool axis of the reference at this period (unit, base frame; references with ax,ay,az):
  // the orientation the controller holds from now on (the point robot has none).
  virtual void set_tool_axis(const Eigen::Vector3d& axis) = 0;
  // The command for the period.
  virtual ControlCommand command(const ControlInput& in) = 0;
  // The joint torque recorded in the sample for a command (empty for the point robot).
  virtual JointVector recorded_torque(const ControlCommand& c) const = 0;
  // Applies the command for dt seconds; returns the simulated plant's share of the wall time (s).
  virtual double apply(const ControlCommand& c, double dt) = 0;
  // fg-hocbf's guiding force enters the nominal through the slew limit FilterOptions::guide_slew.
  virtual bool slews_guidance() const = 0;
  // The planner's extra bodies rigid with the tool (PlanBody relative to the tip at the start).
  virtual std::vector<PlanBody> plan_bodies(const FilterOptions& opt) const = 0;
  // The verdict's whole-body check of the samples (nullptr: none).
  virtual std::unique_ptr<BodyVerifier> body_verifier(const std::vector<SuperEllipsoid>& envelope,
                                                      const FilterOptions& opt, double clearance) const = 0;
  // After the loop: what the controller counted (late rows, clamped steps).
  virtual void finish(FilterResult& res) const = 0;
};

// The tip's clearance (m): FilterOptions::clearance, or when it is < 0 (automatic) the tool radius
// on the Franka (whole_body.tool_radius) and 0 on the point robot.
double tip_clearance(const Robot& robot, const FilterOptions& opt);

// Checks the reference against the robot (the Franka: every row reachable by IK at its tool
// orientation), places the robot at rest at the first reference point (Robot::reset; the Franka:
// at FilterOptions::start_q when given, else by IK with the tool vertical or along the first row's
// axis), fills res's robot description (the
// Franka: limits, body names, the torque before t0) and returns its controller. envelope: the
// super-ellipsoids as given; barrier_sets: the tip's clearance-grown sets; clearance: the tip's (m).
// Throws InputError for an unreachable row or start pose, or a body starting inside its set.
std::unique_ptr<Controller> make_controller(Robot& robot, const std::vector<SuperEllipsoid>& envelope,
                                            const std::vector<SuperEllipsoid>& barrier_sets, const Reference& ref,
                                            const std::string& name, const FilterOptions& opt, double clearance,
                                            FilterResult& res);

}  // namespace fg

// The robot seen by the safety filter: a tool tip whose acceleration is affine in the
// Cartesian force commanded on it,  xdd = drift + B * F  (both in the base frame).
// The Franka model builds B = J M^-1 J^T from its real dynamics (Lg Lf h uses the
// operational-space dynamics, not a point mass); the point robot has B = I / mass.
#pragma once
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

namespace fg {

// Joint-space vectors for output: at most 8 joints, stored inline (no heap allocation per step).
using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 8, 1>;

// What the filter needs at one control step (after Robot::update()).
struct TipState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // tool tip, metres, base frame
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // m/s
  Eigen::Vector3d drift = Eigen::Vector3d::Zero();     // tip acceleration at F = 0 (m/s^2)
  Eigen::Matrix3d B = Eigen::Matrix3d::Identity();     // d(tip acceleration)/dF (1/kg)
};

class Robot {
 public:
  virtual ~Robot() = default;
  virtual std::string name() const = 0;
  // Places the robot with its tool tip at `tip` at rest (Franka: IK with the tool vertical
  // near the ready pose). Throws InputError if unreachable.
  virtual void reset(const Eigen::Vector3d& tip) = 0;
  // Operational-space model at the current state.
  virtual const TipState& tip() const = 0;
  // Applies Cartesian force F on the tip for dt seconds (the controller's torque map is inside:
  // Franka: tau = J^T F + orientation hold + null-space damping + gravity/Coriolis compensation),
  // integrates, and updates tip().
  virtual void step(const Eigen::Vector3d& F, double dt) = 0;
  // Joint-space state for output (empty for the point robot).
  virtual JointVector q() const { return {}; }
  virtual JointVector dq() const { return {}; }
  virtual JointVector tau() const { return {}; }  // last commanded torque
};

}  // namespace fg

#include "safety/point_robot.hpp"

#include <cmath>
#include <stdexcept>

namespace fg {

PointRobot::PointRobot(const PointRobotOptions& opt) : mass_(opt.mass) {
  if (!std::isfinite(mass_) || mass_ <= 0.0)
    throw std::invalid_argument("PointRobot: mass must be finite and > 0");
  tip_.B = Eigen::Matrix3d::Identity() / mass_;
}

void PointRobot::reset(const Eigen::Vector3d& tip) {
  tip_.position = tip;
  tip_.velocity.setZero();
  tip_.drift.setZero();
}

void PointRobot::step(const Eigen::Vector3d& F, double dt) {
  if (!F.allFinite()) throw std::invalid_argument("PointRobot::step: non-finite force");
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("PointRobot::step: dt must be > 0");
  const Eigen::Vector3d a = F / mass_;
  tip_.position += tip_.velocity * dt + 0.5 * dt * dt * a;
  tip_.velocity += a * dt;
}

}  // namespace fg

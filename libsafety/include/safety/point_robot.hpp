// A point mass behind the fg::Robot interface (fg-filter's `--robot point`): the tool tip is a
// mass m with gravity compensated, xdd = F / m, so TipState has drift = 0 and B = I / m.
// step(F, dt) integrates exactly with F held constant over dt (zero-order hold):
//   p += v dt + F/(2m) dt^2,  v += F/m dt.
#pragma once
#include "safety/robot.hpp"

namespace fg {

struct PointRobotOptions {
  double mass = 1.0;  // kg, > 0
};

class PointRobot : public Robot {
 public:
  // Throws std::invalid_argument unless mass is finite and > 0.
  explicit PointRobot(const PointRobotOptions& opt = {});
  std::string name() const override { return "point"; }
  void reset(const Eigen::Vector3d& tip) override;  // at rest at `tip` (m, base frame)
  const TipState& tip() const override { return tip_; }
  // Throws std::invalid_argument for non-finite F or dt <= 0.
  void step(const Eigen::Vector3d& F, double dt) override;

 private:
  double mass_;
  TipState tip_;
};

}  // namespace fg

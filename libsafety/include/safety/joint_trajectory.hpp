// The joint trajectory of a Franka filter run as a table for a libfranka motion generator
// (docs/replay.md): one row per 1 ms control period,
//   t,q1..q7,dq1..dq7     (s, rad, rad/s; the simulated joint state at t = t0 + k ms)
// Row 0 is the start, at rest. A JointPositions generator returns row k's q at its k-th
// callback (a JointVelocities one row k's dq). libfranka (0.8.0, Panda) differentiates commanded
// positions, dq_c = (q_k - q_{k-1}) / 1 ms and so on; joint_trajectory_ratios() gives the worst
// ratio of those differences to its rate-limiter limits, so that a file with all ratios <= 1 is
// passed through the limiter unchanged.
#pragma once
#include "formats/trajectory_csv.hpp"
#include "safety/filter.hpp"

namespace fg {

// Throws std::invalid_argument unless the run has joints and samples 1 ms apart (rate 1000 Hz).
Table joint_trajectory_table(const FilterResult& r);

// Worst |difference| / limit over rows and joints, with libfranka 0.8.0's rate_limiting.h
// limits (kLimitEps = 1e-3 off each; velocity also less 3 lost packets x 1 ms x the
// acceleration limit): of the position-derived velocity, acceleration and jerk (starting at
// rest: the velocity and acceleration before row 0 are 0), and of the q_min/q_max box
// (|q - mid| / half range).
struct JointTrajectoryRatios {
  double q = 0.0, dq = 0.0, ddq = 0.0, jerk = 0.0;
};
JointTrajectoryRatios joint_trajectory_ratios(const FilterResult& r);

}  // namespace fg

// joint_trajectory.hpp: the table is the run's q, dq at 1 ms with row 0 at rest, the velocity
// ratio bounds a direct recomputation from the table, and the arguments are checked (no joints,
// a rate other than 1 kHz).
#include "safety/joint_trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "safety/franka_robot.hpp"
#include "safety/point_robot.hpp"

namespace {

fg::Reference line() {  // 0.1 m in 1 s, min-jerk, 100 Hz
  fg::Reference r;
  for (int k = 0; k <= 100; ++k) {
    const double u = k / 100.0, s = u * u * u * (10 - 15 * u + 6 * u * u);
    r.t.push_back(u);
    r.x.push_back(0.42);
    r.y.push_back(-0.05 + 0.1 * s);
    r.z.push_back(0.35);
  }
  return r;
}

std::vector<fg::SuperEllipsoid> far_plate() {
  fg::SuperEllipsoid se;
  se.center = Eigen::Vector3d(0.6, 0.3, 0.1);
  se.semi_axes = Eigen::Vector3d(0.03, 0.03, 0.003);
  se.exponent = 2;
  return {se};
}

TEST(JointTrajectory, TableAndRatios) {
  fg::FrankaRobotOptions ro;
  ro.gain_ramp_time = 0.5;
  fg::FrankaRobot robot(ro);
  const fg::FilterResult r = fg::run_filter(far_plate(), line(), "line", robot);
  const fg::Table t = fg::joint_trajectory_table(r);
  ASSERT_EQ(t.columns.size(), 15u);
  EXPECT_EQ(t.columns[1], "q1");
  EXPECT_EQ(t.columns[14], "dq7");
  ASSERT_EQ(t.rows.size(), r.samples.size());
  for (int j = 0; j < 7; ++j) EXPECT_EQ(t.rows[0][8 + j], 0.0);  // at rest
  for (std::size_t k = 0; k < t.rows.size(); ++k) {
    EXPECT_EQ(t.rows[k][0], r.samples[k].t);
    for (int j = 0; j < 7; ++j) EXPECT_EQ(t.rows[k][1 + j], r.samples[k].q[j]);
  }
  // Recompute the velocity ratio from the table (libfranka 0.8.0: 2.175 - 1e-3 - 3e-3 (15 - 1e-3) for joint 1).
  double v1 = 0.0;
  for (std::size_t k = 1; k < t.rows.size(); ++k) v1 = std::max(v1, std::abs(t.rows[k][1] - t.rows[k - 1][1]) / 1e-3);
  const fg::JointTrajectoryRatios q = fg::joint_trajectory_ratios(r);
  EXPECT_GE(q.dq, v1 / (2.175 - 1e-3 - 3e-3 * (15 - 1e-3)) * (1 - 1e-12));
  EXPECT_LE(q.dq, 1.0);
  EXPECT_LE(q.ddq, 1.0);
  EXPECT_LE(q.jerk, 1.0);
  EXPECT_LT(q.q, 1.0);
}

TEST(JointTrajectory, RejectsRunsItCannotDescribe) {
  fg::PointRobot point;
  const fg::FilterResult rp = fg::run_filter(far_plate(), line(), "line", point);
  EXPECT_THROW(fg::joint_trajectory_table(rp), std::invalid_argument);
  fg::FrankaRobot robot;
  fg::FilterOptions opt;
  opt.rate = 500.0;
  const fg::FilterResult r = fg::run_filter(far_plate(), line(), "line", robot, opt);
  EXPECT_THROW(fg::joint_trajectory_table(r), std::invalid_argument);
  EXPECT_THROW(fg::joint_trajectory_ratios(r), std::invalid_argument);
}

}  // namespace

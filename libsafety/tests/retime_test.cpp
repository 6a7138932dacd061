// The reference clock's re-timing (retime.hpp) and the torque QP's relaxation tiers
// (franka_controller.hpp): the clock's rate and its slope against finite differences, the
// re-timed reference against the given one, and a Franka scene whose barrier row conflicts with
// the limit rows (a plate above a fast line, alpha 80) filtered with and without re-timing, its
// limits checked by finite differences of the written samples.
#include "safety/retime.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "safety/franka_robot.hpp"
#include "safety/joint_limit_rows.hpp"
#include "formats/error.hpp"
#include "safety/metrics.hpp"
#include "safety/random_scene.hpp"

namespace {

fg::Reference line(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double T) {
  fg::Reference r;
  const int n = static_cast<int>(std::round(T * 100));
  for (int k = 0; k <= n; ++k) {
    const double u = static_cast<double>(k) / n, s = u * u * u * (10 - 15 * u + 6 * u * u);
    const Eigen::Vector3d p = a + s * (b - a);
    r.t.push_back(k / 100.0);
    r.x.push_back(p.x());
    r.y.push_back(p.y());
    r.z.push_back(p.z());
  }
  return r;
}

TEST(RetimeRate, OneFarFromWindowsTheRateInsideAndTheSlopeBounded) {
  const std::vector<fg::RetimeWindow> w = {{1.0, 1.2, 0.5}, {2.0, 2.05, 0.25}, {3.5, 1e300, 0.0}};
  const double slope = 2.0;
  EXPECT_EQ(fg::retime_rate(w, 0.0, slope), 1.0);
  EXPECT_EQ(fg::retime_rate(w, 1.05, slope), 0.5);
  EXPECT_EQ(fg::retime_rate(w, 2.02, slope), 0.25);
  EXPECT_EQ(fg::retime_rate(w, 3.6, slope), 0.0);
  EXPECT_EQ(fg::retime_rate({}, 2.0, slope), 1.0);
  // d rho / dt = rho d rho / ds by central differences in s
  double worst = 0.0;
  for (double s = 0.0; s < 3.49; s += 1e-4) {  // (the stop's kink at 3.5 left out)
    const double h = 1e-6, rho = fg::retime_rate(w, s, slope);
    const double d = (fg::retime_rate(w, s + h, slope) - fg::retime_rate(w, s - h, slope)) / (2 * h);
    worst = std::max(worst, std::abs(rho * d));
    EXPECT_GT(rho, 0.0);
    EXPECT_LE(rho, 1.0);
  }
  EXPECT_LE(worst, slope * (1 + 1e-4));
  EXPECT_GT(worst, slope * 0.99);  // the stop decelerates at the slope given
}

TEST(RetimedReference, FollowsTheGivenPathAtTheControlRateWithTheSlowerClock) {
  const fg::Reference ref = line({0.4, -0.1, 0.3}, {0.5, 0.1, 0.3}, 2.0);
  std::vector<double> s;
  const fg::Reference same = fg::retimed_reference(ref, {}, 1000.0, 2.0, 0.5, s);
  ASSERT_EQ(same.t.size(), 2001u);
  EXPECT_DOUBLE_EQ(s.back(), 2.0);
  for (std::size_t k = 0; k < same.t.size(); k += 10) {  // the given samples, exactly at their rows
    EXPECT_NEAR(same.x[k], ref.x[k / 10], 1e-12);
    EXPECT_NEAR(same.y[k], ref.y[k / 10], 1e-12);
  }
  const std::vector<fg::RetimeWindow> w = {{0.8, 1.2, 0.25}};
  const fg::Reference slow = fg::retimed_reference(ref, w, 1000.0, 2.0, 0.5, s);
  // delay = integral of (1 / rho - 1) ds, by the trapezoid rule on a fine grid
  double delay = 0.0;
  for (double x = 0.0; x < 2.0; x += 1e-5)
    delay += 0.5 * 1e-5 * (1 / fg::retime_rate(w, x, 2.0) + 1 / fg::retime_rate(w, x + 1e-5, 2.0) - 2);
  EXPECT_NEAR(slow.t.back() - 2.0, delay, 2e-3);
  EXPECT_GT(delay, 1.2);
  for (std::size_t k = 1; k + 1 < slow.t.size(); ++k) {
    EXPECT_NEAR(slow.t[k] - slow.t[k - 1], 1e-3, 1e-12);
    // the velocity column against the central difference of the written positions
    const double vx = (slow.x[k + 1] - slow.x[k - 1]) / 2e-3, vy = (slow.y[k + 1] - slow.y[k - 1]) / 2e-3;
    EXPECT_NEAR(slow.vx[k], vx, 2e-3) << k;
    EXPECT_NEAR(slow.vy[k], vy, 2e-3) << k;
  }
}

TEST(RetimedReference, AStopRestsBeforeItsTimeAndEndsAfterTheSettleTime) {
  const fg::Reference ref = line({0.4, -0.1, 0.3}, {0.5, 0.1, 0.3}, 2.0);
  std::vector<double> s;
  const double inf = std::numeric_limits<double>::infinity();
  const fg::Reference r = fg::retimed_reference(ref, {{1.0, inf, 0.0}}, 1000.0, 2.0, 0.5, s);
  EXPECT_LT(s.back(), 1.0);
  EXPECT_GT(s.back(), 0.95);
  EXPECT_EQ(r.vx.back(), 0.0);
  EXPECT_EQ(r.vy.back(), 0.0);
  std::size_t rest = 0;
  while (r.vx[rest] != 0.0 || rest == 0) ++rest;
  EXPECT_NEAR(r.t.back() - r.t[rest], 0.5, 1.5e-3);
  for (std::size_t k = rest; k < r.t.size(); ++k) EXPECT_EQ(r.x[k], r.x[rest]);
}

// A horizontal plate above a fast line: with alpha 80 the shaft's barrier row turns on so fast that
// it conflicts with the torque-rate, acceleration and jerk rows at one step.
struct Scene {
  std::vector<fg::SuperEllipsoid> env;
  fg::Reference ref;
};

Scene conflict_scene() {  // scripts/limit_scenes.py scene 6009
  Scene sc;
  fg::SuperEllipsoid se;
  se.center = Eigen::Vector3d(0.5355187866377853, 0.09708127577439837, 0.26007762322923755);
  se.rotation << -0.06727695856168962, 0.9977343388130373, 0.0, -0.9977343388130373, -0.06727695856168962, 0.0, 0, 0, 1;
  se.semi_axes = Eigen::Vector3d(0.043533618823457, 0.042395912360179755, 0.0033924268879304007);
  se.exponent = 3;
  sc.env.push_back(se);
  sc.ref = line({0.5355187866377853, -0.03285629185057995, 0.20392852015936805},
                {0.5355187866377853, 0.2270188433993767, 0.20392852015936805}, 2.28);
  return sc;
}

fg::FilterOptions conflict_options() {
  fg::FilterOptions opt;
  opt.method = fg::FilterMethod::hocbf;
  opt.barrier.alpha1 = opt.barrier.alpha2 = 80.0;
  opt.check_substeps = 4;
  return opt;
}

// The worst ratio to panda.md's limits by finite differences of the samples' dq and tau (the
// test's own arithmetic; metrics.hpp's rule).
double worst_limit_ratio(const fg::FilterResult& r) {
  const double ddq_max[7] = {15, 7.5, 10, 12.5, 15, 20, 20}, jerk[7] = {7500, 3750, 5000, 6250, 7500, 10000, 10000};
  const double dq_max[7] = {2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61}, tau_max[7] = {87, 87, 87, 87, 12, 12, 12};
  double worst = 0.0;
  for (int j = 0; j < 7; ++j) {
    double a_prev = 0.0;
    for (std::size_t k = 0; k + 1 < r.samples.size(); ++k) {
      const auto &s = r.samples[k], &n = r.samples[k + 1];
      const double a = (n.dq[j] - s.dq[j]) / 1e-3;
      worst = std::max({worst, std::abs(s.dq[j]) / dq_max[j], std::abs(a) / ddq_max[j],
                        std::abs(a - a_prev) / 1e-3 / jerk[j], std::abs(s.tau[j]) / tau_max[j]});
      if (k > 0) worst = std::max(worst, std::abs(s.tau[j] - r.samples[k - 1].tau[j]) / 1e-3 / 1000.0);
      a_prev = a;
    }
  }
  return worst;
}

fg::FrankaRobotOptions franka() {
  fg::FrankaRobotOptions ro;
  ro.gain_ramp_time = 0.5;  // as fg-filter
  return ro;
}

TEST(RetimeFranka, WithoutRetimingTheBarrierRowIsRelaxedAndEveryLimitRowKept) {
  const Scene sc = conflict_scene();
  fg::FilterOptions opt = conflict_options();
  opt.retime.enabled = false;
  fg::FrankaRobot robot(franka());
  const fg::FilterResult r = fg::run_filter_retimed(sc.env, sc.ref, "scene", robot, opt);
  ASSERT_GE(r.infeasible_steps, 1);
  ASSERT_GE(r.relaxed_rows, 1);
  for (const fg::RowRelaxation& x : r.relaxations) {
    EXPECT_EQ(x.tier, 1) << x.row;
    EXPECT_TRUE(x.row.find("superellipsoids") != std::string::npos || x.row.find("barrier") != std::string::npos)
        << x.row;
    EXPECT_GT(x.amount, 0.0);
  }
  EXPECT_LE(worst_limit_ratio(r), 1.0);
  EXPECT_FALSE(r.retime.enabled);
  const fg::Metrics m = fg::compute_metrics(r);
  EXPECT_NE(fg::verdict_message(m, r, false).find("rows relaxed"), std::string::npos);
}

TEST(RetimeFranka, RetimingSlowsTheClockBeforeTheConflictAndNeedsNoRelaxation) {
  const Scene sc = conflict_scene();
  const fg::FilterOptions opt = conflict_options();
  fg::FrankaRobot robot(franka());
  const fg::FilterResult r = fg::run_filter_retimed(sc.env, sc.ref, "scene", robot, opt);
  EXPECT_EQ(r.infeasible_steps, 0);
  EXPECT_EQ(r.relaxed_rows, 0);
  EXPECT_TRUE(r.retime.enabled);
  EXPECT_GE(r.retime.runs, 2);
  EXPECT_FALSE(r.retime.stopped);
  ASSERT_FALSE(r.retime.intervals.empty());
  EXPECT_LT(r.retime.intervals.front().min_rate, 1.0);
  // the delay from the written columns: the run's span less the reference's
  EXPECT_NEAR(r.retime.delay, r.samples.back().t - r.samples.front().t - 2.28, 1.5e-3);
  EXPECT_GT(r.retime.delay, 0.0);
  // the written reference column ends at the given reference's end
  EXPECT_NEAR(r.samples.back().p_ref.y(), sc.ref.y.back(), 1e-12);
  EXPECT_LE(worst_limit_ratio(r), 1.0);
  // same inputs, same result
  fg::FrankaRobot robot2(franka());
  const fg::FilterResult r2 = fg::run_filter_retimed(sc.env, sc.ref, "scene", robot2, opt);
  ASSERT_EQ(r2.samples.size(), r.samples.size());
  EXPECT_EQ(r2.samples.back().q, r.samples.back().q);
}

TEST(RetimeFranka, WhenSlowingIsNotAllowedTheRunStopsBeforeTheConflict) {
  const Scene sc = conflict_scene();
  fg::FilterOptions opt = conflict_options();
  opt.retime.min_rate = 0.9;  // a halving is below it: stop at once
  fg::FrankaRobot robot(franka());
  const fg::FilterResult r = fg::run_filter_retimed(sc.env, sc.ref, "scene", robot, opt);
  ASSERT_TRUE(r.retime.stopped);
  EXPECT_EQ(r.infeasible_steps, 0);
  EXPECT_LT(r.retime.stop_reference_t, 0.8);  // before the conflict (t = 0.772) less the lead
  EXPECT_NEAR(r.samples.back().t - r.retime.stop_t, opt.retime.settle, 1.5e-3);
  EXPECT_LE(worst_limit_ratio(r), 1.0);
  for (int j = 0; j < 7; ++j) EXPECT_LT(std::abs(r.samples.back().dq[j]), 0.05);  // braked to (near) rest
  const fg::Metrics m = fg::compute_metrics(r);
  const std::string why = fg::verdict_message(m, r, false);
  EXPECT_NE(why.find("stopped at t = "), std::string::npos) << why;
  EXPECT_NE(why.find("needed a relaxation"), std::string::npos) << why;
}

TEST(RetimeFranka, TheLastRunLeftIsAStop) {
  const Scene sc = conflict_scene();
  fg::FilterOptions opt = conflict_options();
  opt.retime.max_runs = 2;
  fg::FrankaRobot robot(franka());
  const fg::FilterResult r = fg::run_filter_retimed(sc.env, sc.ref, "scene", robot, opt);
  EXPECT_EQ(r.retime.runs, 2);
  EXPECT_TRUE(r.retime.stopped);
  EXPECT_EQ(r.infeasible_steps, 0);
  opt.retime.max_runs = 1;  // the reference as given, its relaxation reported
  fg::FrankaRobot robot1(franka());
  const fg::FilterResult r1 = fg::run_filter_retimed(sc.env, sc.ref, "scene", robot1, opt);
  EXPECT_EQ(r1.retime.runs, 1);
  EXPECT_FALSE(r1.retime.stopped);
  EXPECT_GE(r1.infeasible_steps, 1);
}

// Seeded random scenes (random_scene.hpp: 1-3 super-ellipsoids, a constant-speed line through one
// of them), fg-hocbf and hocbf alternating, alpha 80: every written limit ratio <= 1, and no
// relaxed step unless the run stopped or used up its runs; the report's verdict agrees.
TEST(RetimeFranka, RandomScenesKeepEveryLimit) {
  int ran = 0, retimed = 0;
  for (std::uint64_t seed = 7000; seed < 7012; ++seed) {
    const fg::RandomScene sc = fg::random_scene(seed);
    fg::FilterOptions opt = conflict_options();
    opt.method = seed % 2 ? fg::FilterMethod::hocbf : fg::FilterMethod::fg_hocbf;
    fg::FrankaRobot robot(franka());
    fg::FilterResult r;
    try {
      r = fg::run_filter_retimed(sc.envelope, sc.reference, "scene", robot, opt);
    } catch (const fg::InputError&) {
      continue;  // a start inside a grown set or out of reach: not a scene
    }
    ++ran;
    retimed += r.retime.runs > 1;
    EXPECT_LE(worst_limit_ratio(r), 1.0) << seed;
    if (!r.retime.stopped && r.retime.runs < opt.retime.max_runs) {
      EXPECT_EQ(r.infeasible_steps, 0) << seed;
    }
    const fg::Metrics m = fg::compute_metrics(r);
    EXPECT_TRUE(m.within_limits) << seed;
  }
  EXPECT_GE(ran, 6);
  std::printf("random scenes: %d run, %d re-timed\n", ran, retimed);
}

TEST(RetimeFranka, BadOptionsAreRefused) {
  const Scene sc = conflict_scene();
  fg::FilterOptions opt = conflict_options();
  fg::FrankaRobot robot(franka());
  opt.retime.factor = 1.0;
  EXPECT_THROW(fg::run_filter_retimed(sc.env, sc.ref, "scene", robot, opt), std::invalid_argument);
  opt = conflict_options();
  opt.retime.max_runs = 0;
  EXPECT_THROW(fg::run_filter_retimed(sc.env, sc.ref, "scene", robot, opt), std::invalid_argument);
}

}  // namespace

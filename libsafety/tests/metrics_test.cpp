// metrics.hpp's verdict on hand-made runs with known finite differences: each limit ratio
// equals its hand computation, one broken limit / body part / unfinished task flips exactly
// its own answer, and the message names it.
#include "safety/metrics.hpp"

#include <gtest/gtest.h>

#include "safety/franka_model.hpp"
#include "safety/joint_limit_rows.hpp"

namespace {

// 11 samples 1 ms apart, joint 2 (index 1) accelerating at a constant 2 rad/s^2 from rest, the
// torque rising 0.5 N m per period from tau_before.
fg::FilterResult run() {
  const fg::FrankaModel m = fg::make_franka_model();
  fg::FilterResult r;
  r.q_min = m.q_min;
  r.q_max = m.q_max;
  r.dq_max = m.dq_max;
  r.ddq_max = m.ddq_max;
  r.jerk_max = fg::franka_jerk_max();
  r.tau_max = m.tau_max;
  r.taudot_max = fg::franka_taudot_max();
  r.tau_before = fg::Vector7d::Constant(1.0);
  r.has_joint_limits = true;
  r.goal = Eigen::Vector3d(0.5, 0, 0.3);
  r.body_names = {"tool"};
  r.body_min = {0.5};
  r.body_inside_samples = {0};
  r.body_first_inside_t = {-1.0};
  for (int k = 0; k <= 10; ++k) {
    fg::FilterSample s;
    s.t = k * 1e-3;
    s.p = s.p_ref = r.goal;
    s.h_min = s.h_min_between = 1.0;
    fg::Vector7d q = m.q_ready, dq = fg::Vector7d::Zero(), tau = fg::Vector7d::Constant(1.0);
    q[1] += 0.5 * 2.0 * s.t * s.t;
    dq[1] = 2.0 * s.t;
    tau[3] = 1.0 + 0.5 * std::min(k + 1, 10);  // the last row repeats the one before
    s.q = q;
    s.dq = dq;
    s.tau = tau;
    r.samples.push_back(s);
  }
  fg::TargetSpec target;  // the last row's (no target column)
  target.position = r.goal;
  target.t_first = target.t_last = r.samples.back().t;
  r.targets = {target};
  return r;
}

TEST(Metrics, LimitRatiosAreTheFiniteDifferences) {
  const fg::Metrics m = fg::compute_metrics(run());
  EXPECT_TRUE(m.collision_free);
  EXPECT_TRUE(m.within_limits);
  EXPECT_TRUE(m.task_done);
  EXPECT_NEAR(m.ddq.ratio, 2.0 / 7.5, 1e-9);          // joint 2's ddq limit
  EXPECT_EQ(m.ddq.joint, 1);
  EXPECT_NEAR(m.jerk.ratio, 2.0 / 1e-3 / 3750, 1e-6);  // the step from rest to 2 rad/s^2 in one period
  EXPECT_NEAR(m.dtau.ratio, 0.5 / 1e-3 / 1000, 1e-9);  // 0.5 N m per ms of 1000 N m/s
  EXPECT_EQ(m.dtau.joint, 3);
  EXPECT_NEAR(m.dq.ratio, 2.0 * 0.010 / 2.175, 1e-9);
  EXPECT_EQ(fg::verdict_message(m, run()), "");
}

TEST(Metrics, EachFailureFlipsItsOwnAnswer) {
  fg::FilterResult r = run();
  r.samples[5].tau[0] += 2.0;  // a 2 N m step: 2x the torque-rate limit
  fg::Metrics m = fg::compute_metrics(r);
  EXPECT_FALSE(m.within_limits);
  EXPECT_TRUE(m.collision_free);
  EXPECT_NEAR(m.dtau.ratio, 2.0, 1e-9);
  EXPECT_NE(fg::verdict_message(m, r).find("breaks the dtau limit"), std::string::npos);

  r = run();
  r.body_inside_samples = {3};
  r.body_first_inside_t = {0.004};
  m = fg::compute_metrics(r);
  EXPECT_FALSE(m.collision_free);
  EXPECT_TRUE(m.within_limits);
  EXPECT_NE(fg::verdict_message(m, r).find("tool inside"), std::string::npos);

  r = run();
  r.samples.back().p += Eigen::Vector3d(0.02, 0, 0);
  m = fg::compute_metrics(r, 0.01);
  EXPECT_FALSE(m.task_done);
  EXPECT_TRUE(m.collision_free && m.within_limits);
  EXPECT_EQ(fg::verdict_message(m, r, false), "");
  EXPECT_EQ(fg::verdict_message(m, r, true).rfind("task not done", 0), 0u);
  EXPECT_TRUE(fg::compute_metrics(r, 0.05).task_done);
  ASSERT_EQ(m.targets.size(), 1u);
  EXPECT_EQ(m.targets[0].closest, 0.0);  // the samples before the last were on it
  EXPECT_EQ(m.targets[0].reason, "blocked on the way");  // the tip is at rest there
}

TEST(Metrics, ATargetIsReachedOnlyWhenHeldOverItsWholeDwell) {
  fg::FilterResult r = run();
  fg::TargetSpec dwell;
  dwell.id = 2;
  dwell.position = r.goal;
  dwell.t_first = r.samples[2].t;
  dwell.t_last = r.samples[6].t;
  r.targets = {dwell};
  fg::Metrics m = fg::compute_metrics(r, 0.001);
  ASSERT_EQ(m.targets.size(), 1u);
  EXPECT_TRUE(m.targets[0].reached);
  EXPECT_NEAR(m.targets[0].dwell_held, r.samples[6].t - r.samples[2].t, 1e-12);
  r.samples[4].p += Eigen::Vector3d(0, 0.002, 0);  // one sample of the dwell 2 mm off
  m = fg::compute_metrics(r, 0.001);
  EXPECT_FALSE(m.targets[0].reached);
  EXPECT_FALSE(m.task_done);
  EXPECT_NE(fg::task_message(m).find("target 2 missed"), std::string::npos);
  r.targets[0].inside_grown = true;
  EXPECT_EQ(fg::compute_metrics(r, 0.001).targets[0].reason, "inside the grown envelope");
}

}  // namespace

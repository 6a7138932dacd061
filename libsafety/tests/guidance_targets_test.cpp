// The planned guidance never moves an inspection target (guidance_plan.hpp 5): a detour whose
// rise, hold or fall would cover a target is cut there and says so; through the filter, the
// guided nominal on a target's rows is the reference's own tracking force, bit for bit, and the
// target is reached.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "safety/filter.hpp"
#include "safety/guidance_plan.hpp"
#include "safety/metrics.hpp"
#include "safety/nominal.hpp"
#include "safety/franka_robot.hpp"
#include "safety/point_robot.hpp"
#include "plate_scene.hpp"

namespace {

using Vec3 = Eigen::Vector3d;

using fg_test::plate;

// Along -y at x = 0.52, z = 0.3 (through the plate's +x half) at 0.1 m/s, 100 rows/s: from
// y = 0.1 to y_target, 0.5 s of settling there, then `dwell` s at rest (target 1 when `mark`),
// then on to y = -0.1.
fg::Reference through_plate(double y_target, double dwell, bool mark) {
  fg::Reference ref;
  double t = 0.0;
  auto row = [&](double y, int k) {
    ref.t.push_back(t);
    ref.x.push_back(0.52);
    ref.y.push_back(y);
    ref.z.push_back(0.3);
    ref.target.push_back(k);
    t += 0.01;
  };
  const int n1 = static_cast<int>(std::lround((0.1 - y_target) / 0.001));
  for (int i = 0; i < n1; ++i) row(0.1 - 0.001 * i, 0);
  for (int i = 0; i < 50; ++i) row(y_target, 0);
  for (int i = 0; i <= static_cast<int>(std::lround(dwell * 100)); ++i) row(y_target, mark ? 1 : 0);
  const int n2 = static_cast<int>(std::lround((y_target + 0.1) / 0.001));
  for (int i = 1; i <= n2; ++i) row(y_target - 0.001 * i, 0);
  if (!mark) ref.target.clear();
  return ref;
}

// The reference's own tracking force (eq. 20) at a sample, as the filter computed it before the
// guidance was added.
Vec3 tracking(const fg::FilterSample& s, const fg::FilterOptions& opt) {
  return fg::nominal_force(s.p_ref, s.v_ref, s.p, s.v, opt.nominal);
}

TEST(GuidanceTargets, PlanPinIsExactlyZeroAndTheCutIsRecorded) {
  // The plan alone, on the reference with its dwell removed: the target at plan time 0.5 s lies
  // in the rise the plate's detour would have (about 0.24-0.83 s).
  const fg::SuperEllipsoid se = plate(Vec3(0.5, 0.0, 0.3), 0.05, 0.05);
  std::vector<double> t;
  std::vector<Vec3> p;
  for (int i = 0; i <= 400; ++i) {
    t.push_back(i * 0.005);
    p.push_back(Vec3(0.52, 0.1 - 0.1 * i * 0.005, 0.3));
  }
  const std::vector<fg::PlanBody> tip(1);
  const fg::GuidancePlan free({se}, t, p, tip);
  ASSERT_EQ(free.detours().size(), 1u);
  const fg::PlannedDetour& d0 = free.detours()[0];
  ASSERT_TRUE(d0.open);
  ASSERT_LT(d0.hold_begin - d0.rise, 0.5);  // without the pin the rise covers t = 0.5
  Vec3 o, od, odd;
  free.offset(0.5, o, od, odd);
  ASSERT_GT(o.norm(), 1e-3);

  const fg::GuidancePlan pinned({se}, t, p, tip, {}, {{1, 0.5}});
  ASSERT_EQ(pinned.detours().size(), 1u);
  const fg::PlannedDetour& d = pinned.detours()[0];
  EXPECT_TRUE(d.open);
  EXPECT_EQ(d.target_cut, 1);
  EXPECT_EQ(d.cut, "rise shortened");
  EXPECT_NEAR(d.hold_begin - d.rise, 0.5, 1e-12);
  pinned.offset(0.5, o, od, odd);
  EXPECT_EQ(o, Vec3::Zero());
  EXPECT_EQ(od, Vec3::Zero());
  for (double s = 0.0; s <= 0.5; s += 0.005) {
    pinned.offset(s, o, od, odd);
    EXPECT_EQ(o, Vec3::Zero()) << s;
  }
  EXPECT_EQ(pinned.residual_conflicts(), 0);  // the shift is still complete before the plate

  // A pin inside the hold splits the detour; a part with no time left to hold is dropped.
  const fg::GuidancePlan split({se}, t, p, tip, {}, {{2, 0.95}});
  for (const fg::PlannedDetour& x : split.detours()) EXPECT_EQ(x.target_cut, 2);
  split.offset(0.95, o, od, odd);
  EXPECT_EQ(o, Vec3::Zero());
}

TEST(GuidanceTargets, FilterNominalOnTheTargetRowsIsTheReferenceAndTheTargetIsReached) {
  // Point robot; the target 5 cm before the plate with a 1 s dwell: the detour's rise would have
  // started 0.26 s (plan time) before it. Now the rise starts at the target.
  const fg::SuperEllipsoid se = plate(Vec3(0.5, 0.0, 0.3), 0.05, 0.05);
  const fg::Reference ref = through_plate(0.05, 1.0, true);
  fg::PointRobot robot;
  fg::FilterOptions opt;
  const fg::FilterResult r = fg::run_filter({se}, ref, "ref", robot, opt);
  const fg::Metrics m = fg::compute_metrics(r, opt.goal_tolerance);
  ASSERT_EQ(r.targets.size(), 1u);
  ASSERT_FALSE(r.detours.empty());
  EXPECT_EQ(r.detours[0].target_cut, 1);
  ASSERT_EQ(r.plan_notes.size(), 1u);
  EXPECT_NE(r.plan_notes[0].find("rise shortened at target 1"), std::string::npos) << r.plan_notes[0];
  EXPECT_TRUE(m.collision_free);
  const fg::TargetSpec& tg = r.targets[0];
  long rows = 0;
  double worst = 0.0;
  for (const fg::FilterSample& s : r.samples) {
    if (s.t < tg.t_first - 1e-9 || s.t > tg.t_last + 1e-9 || &s == &r.samples.back()) continue;
    ++rows;
    EXPECT_LT((s.p_ref - tg.position).norm(), 1e-12) << s.t;
    EXPECT_EQ(s.nominal, tracking(s, opt)) << s.t;  // no guidance at all on the target's rows
    worst = std::max(worst, (s.p - tg.position).norm());
  }
  EXPECT_GT(rows, 90);
  EXPECT_LT(worst, opt.goal_tolerance);
  EXPECT_TRUE(m.task_done) << fg::task_message(m);
  // The detour still flies: past the plate, clear of it, well off the straight line.
  EXPECT_GT(m.peak_lateral, 0.02);
}

TEST(GuidanceTargets, DwellsDoNotChangeThePlanOrItsPins) {
  // The same reference with and without a 2 s pause at the target: the same detours, and no
  // guidance on the target's rows.
  const fg::SuperEllipsoid se = plate(Vec3(0.5, 0.0, 0.3), 0.05, 0.05);
  fg::PointRobot r1, r2;
  fg::FilterOptions opt;
  const fg::FilterResult a = fg::run_filter({se}, through_plate(0.05, 0.2, true), "a", r1, opt);
  const fg::FilterResult b = fg::run_filter({se}, through_plate(0.05, 2.2, true), "b", r2, opt);
  ASSERT_EQ(a.detours.size(), b.detours.size());
  for (std::size_t k = 0; k < a.detours.size(); ++k) {
    EXPECT_NEAR((a.detours[k].offset - b.detours[k].offset).norm(), 0.0, 1e-12);
    EXPECT_EQ(a.detours[k].cut, b.detours[k].cut);
    EXPECT_NEAR(a.detours[k].conflict_begin + 2.0, b.detours[k].conflict_begin, 1e-9);
  }
}

// Two rest-to-rest minimum-jerk moves along -y at x = 0.52, z = 0.3 (1 s each, 100 rows/s):
// y = 0.1 -> 0.02 -> -0.1, with `dwell` s at rest at the junction (one row when 0). The plate's
// detour (conflict at |y| < 2 mm, about 0.27 s into the second move) rises across the junction.
fg::Reference two_moves(double dwell) {
  fg::Reference ref;
  double t = 0.0;
  auto row = [&](double y) {
    ref.t.push_back(t);
    ref.x.push_back(0.52);
    ref.y.push_back(y);
    ref.z.push_back(0.3);
    t += 0.01;
  };
  auto move = [&](double y0, double y1) {
    for (int i = 0; i < 100; ++i) {
      const double u = i / 100.0;
      row(y0 + (y1 - y0) * u * u * u * (10 - 15 * u + 6 * u * u));
    }
  };
  move(0.1, 0.02);
  for (int i = 0; i < std::max(1, static_cast<int>(std::lround(dwell * 100))); ++i) row(0.02);
  move(0.02, -0.1);
  for (int i = 0; i < 50; ++i) row(-0.1);
  return ref;
}

// The largest distance from a point of P (every 5th) to the polyline Q.
double path_distance(const std::vector<Vec3>& P, const std::vector<Vec3>& Q) {
  double worst = 0.0;
  for (std::size_t i = 0; i < P.size(); i += 5) {
    double best = 1e9;
    for (std::size_t k = 0; k + 1 < Q.size(); ++k) {
      const Vec3 ab = Q[k + 1] - Q[k];
      const double L = ab.squaredNorm();
      const double u = L > 0 ? std::clamp((P[i] - Q[k]).dot(ab) / L, 0.0, 1.0) : 0.0;
      best = std::min(best, (Q[k] + u * ab - P[i]).norm());
    }
    worst = std::max(worst, best);
  }
  return worst;
}

// The tip's path of a run (every sample).
std::vector<Vec3> tip_path(const fg::FilterResult& r) {
  std::vector<Vec3> p;
  for (const auto& s : r.samples) p.push_back(s.p);
  return p;
}

TEST(GuidanceRests, ATransitionUnderWayAtARestMeetsItAtRest) {
  // The plan alone on the reference's grid: the rise across the junction (t = 1 s, where the
  // reference rests) is split there, with do/dt = d2o/dt2 = 0; off (rest_speed 0), it runs on.
  const fg::SuperEllipsoid se = plate(Vec3(0.5, 0.0, 0.3), 0.05, 0.05);
  const fg::Reference ref = two_moves(0.0);
  std::vector<double> t;
  std::vector<Vec3> p;
  for (int i = 0; i <= 400; ++i) {  // 5 ms grid over the 2 s of motion
    const double ti = i * 0.005, x = ti * 100.0;
    const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(x), ref.t.size() - 2);
    const double u = x - static_cast<double>(k);
    t.push_back(ti);
    p.push_back(Vec3(0.52, ref.y[k] + (ref.y[k + 1] - ref.y[k]) * u, 0.3));
  }
  const std::vector<fg::PlanBody> tip(1);
  fg::GuidancePlanOptions off;
  off.rest_speed = 0.0;
  const fg::GuidancePlan a({se}, t, p, tip, off), b({se}, t, p, tip);
  ASSERT_EQ(a.detours().size(), 1u);
  const fg::PlannedDetour& d = a.detours()[0];
  ASSERT_LT(d.hold_begin - d.rise, 1.0);
  ASSERT_GT(d.hold_begin, 1.0);
  Vec3 o, od, odd, o2, od2, odd2;
  a.offset(1.0, o, od, odd);
  EXPECT_GT(od.norm(), 0.01);  // before: the offset moves at full rate while the reference rests
  double still = 1e9;  // the rest is the grid's slowest point near the junction
  for (double r : {0.995, 1.0, 1.005}) {
    b.offset(r, o2, od2, odd2);
    if (od2.norm() + odd2.norm() < still) still = od2.norm() + odd2.norm();
    EXPECT_LT((o2 - o).norm(), 2e-3);  // near the offset it had
  }
  EXPECT_LT(still, 1e-9);
  for (double s = 0.0; s <= 2.0; s += 0.001) {  // continuous, and the same away from the rise
    b.offset(s, o, od, odd);
    b.offset(s + 0.001, o2, od2, odd2);
    EXPECT_LT((o2 - o).norm(), 3e-4) << s;
  }
  a.offset(1.5, o, od, odd);
  b.offset(1.5, o2, od2, odd2);
  EXPECT_EQ(o, o2);
}

TEST(GuidanceRests, ADwellInsertedWhereTheDetourRisesKeepsThePath) {
  // Point robot: the same reference with a 2 s dwell at the junction and without: the tip's
  // paths within 1 mm of each other both ways, and during the dwell the tip holds still.
  const fg::SuperEllipsoid se = plate(Vec3(0.5, 0.0, 0.3), 0.05, 0.05);
  fg::FilterOptions opt;
  fg::PointRobot r1, r2;
  const fg::FilterResult a = fg::run_filter({se}, two_moves(0.0), "a", r1, opt);
  const fg::FilterResult b = fg::run_filter({se}, two_moves(2.0), "b", r2, opt);
  ASSERT_FALSE(a.detours.empty());
  const std::vector<Vec3> pa = tip_path(a), pb = tip_path(b);
  const double ab = path_distance(pb, pa), ba = path_distance(pa, pb);
  EXPECT_LT(ab, 1e-3);
  EXPECT_LT(ba, 1e-3);
  std::printf("dwell path -> path: %.3f mm, path -> dwell path: %.3f mm\n", 1e3 * ab, 1e3 * ba);
  EXPECT_TRUE(fg::compute_metrics(b, opt.goal_tolerance).collision_free);
  // Without the split at rests (rest_speed 0: the offset froze mid-rise during the dwell).
  fg::FilterOptions before = opt;
  before.plan.rest_speed = 0.0;
  fg::PointRobot r3, r4;
  const fg::FilterResult c = fg::run_filter({se}, two_moves(0.0), "c", r3, before);
  const fg::FilterResult e = fg::run_filter({se}, two_moves(2.0), "e", r4, before);
  const std::vector<Vec3> pc = tip_path(c), pe = tip_path(e);
  std::printf("rest_speed 0: dwell path -> path: %.3f mm, path -> dwell path: %.3f mm\n",
              1e3 * path_distance(pe, pc), 1e3 * path_distance(pc, pe));
}

TEST(GuidanceRests, OnTheFrankaADwellKeepsThePathWithDecoupledTracking) {
  // The Franka, fg-hocbf, the same two moves with a 2 s dwell at the junction and without.
  // --tracking decoupled: the paths within 1 mm of each other both ways. --tracking paper: the
  // tip lags the reference and, without the dwell, turns back short of the junction (printed,
  // and more than the decoupled difference).
  const fg::SuperEllipsoid se = plate(Vec3(0.5, 0.0, 0.3), 0.05, 0.05);
  double diff[2] = {0.0, 0.0};
  for (const fg::Tracking tr : {fg::Tracking::paper, fg::Tracking::decoupled}) {
    fg::FilterOptions opt;
    opt.tracking = tr;
    fg::FrankaRobot r1, r2;
    const fg::FilterResult a = fg::run_filter({se}, two_moves(0.0), "a", r1, opt);
    const fg::FilterResult b = fg::run_filter({se}, two_moves(2.0), "b", r2, opt);
    const double ab = path_distance(tip_path(b), tip_path(a)), ba = path_distance(tip_path(a), tip_path(b));
    std::printf("tracking %s: dwell path -> path %.3f mm, path -> dwell path %.3f mm\n", fg::to_string(tr),
                1e3 * ab, 1e3 * ba);
    diff[tr == fg::Tracking::decoupled] = std::max(ab, ba);
    if (tr == fg::Tracking::decoupled) {
      EXPECT_LT(ab, 1e-3);
      EXPECT_LT(ba, 1e-3);
      EXPECT_TRUE(fg::compute_metrics(a, opt.goal_tolerance).collision_free);
      EXPECT_TRUE(fg::compute_metrics(b, opt.goal_tolerance).collision_free);
      EXPECT_EQ(a.infeasible_steps, 0);
      EXPECT_EQ(b.infeasible_steps, 0);
    }
  }
  EXPECT_LT(diff[1], diff[0]);
}

}  // namespace

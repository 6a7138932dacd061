// The planned guidance (guidance_plan.hpp) on hand-made scenes whose answers are known: the
// nearer open rim is chosen, a blocked side is avoided, neighbouring conflicts are joined, the
// profile is C2 and zero away from detours, the clock never runs backwards; and, through the
// filter on the point robot, the detour it plans is the one flown.
#include <gtest/gtest.h>

#include <cmath>

#include "safety/barrier.hpp"
#include "safety/filter.hpp"
#include "safety/guidance_plan.hpp"
#include "safety/metrics.hpp"
#include "safety/point_robot.hpp"
#include "plate_scene.hpp"

namespace {

using Vec3 = Eigen::Vector3d;

using fg_test::plate;

// A straight reference along -y from y0 to y1 at x, z, speed v, sampled on the plan's grid.
void line(double x, double z, double y0, double y1, double v, double h, std::vector<double>& t,
          std::vector<Vec3>& p) {
  const double T = std::abs(y1 - y0) / v;
  const int n = static_cast<int>(std::ceil(T / h - 1e-9));
  for (int i = 0; i <= n; ++i) {
    const double ti = std::min(T, i * h);
    t.push_back(i * h);
    p.push_back(Vec3(x, y0 + (y1 - y0) * ti / T, z));
  }
}

// The smallest shift along +-x that clears the tip (radius r + margin) of the plate: the rim
// of the grown set along x at the reference's height (z = centre: the rim is the semi-axis).
TEST(GuidancePlan, ChoosesTheNearerOpenRim) {
  const fg::SuperEllipsoid se = plate(Vec3(0.5, 0.0, 0.3), 0.05, 0.05);
  std::vector<double> t;
  std::vector<Vec3> p;
  line(0.52, 0.3, 0.1, -0.1, 0.1, 0.005, t, p);  // crosses 0.02 m on the +x side of the centre
  const std::vector<fg::PlanBody> tip(1);
  fg::GuidancePlanOptions o;
  const fg::GuidancePlan plan({se}, t, p, tip, o);
  ASSERT_EQ(plan.detours().size(), 1u);
  const auto& d = plan.detours()[0];
  ASSERT_TRUE(d.open);
  EXPECT_GT(d.offset.x(), 0.0);  // the +x rim: 0.03 m away, the -x rim 0.07 m
  const double rim = fg::offset_superellipsoid(se, o.margin).semi_axes.x();  // grown half-width
  EXPECT_NEAR(d.offset.x(), 0.5 + rim - 0.52, 2 * o.offset_tolerance + 1e-9);
  EXPECT_NEAR(d.offset.y(), 0.0, 1e-9);
  EXPECT_NEAR(d.offset.z(), 0.0, 1e-9);
  EXPECT_GT(d.opposite_shift, d.shift + 0.01);  // the other half: over or under (0.06 m), or -x
  EXPECT_EQ(plan.residual_conflicts(), 0);
  // The planned path is clear of the plate at every grid point.
  for (std::size_t i = 0; i < t.size(); ++i) {
    Vec3 off, od;
    plan.offset(t[i], off, od);
    EXPECT_GT(se.sigma(p[i] + off), 0.0) << t[i];
  }
}

TEST(GuidancePlan, AvoidsASideBlockedByANeighbouringBlade) {
  // The same plate, and a taller second one beside its near (+x) rim in the same plane, 6 mm
  // away: a tip of 4 mm radius (the endoscope's) cannot pass between them, so the +x side is
  // closed; the plan goes another way (over, under or round the far rim: whichever is
  // shortest; only +x is excluded here).
  const fg::SuperEllipsoid a = plate(Vec3(0.5, 0.0, 0.3), 0.05, 0.05),
                           b = plate(Vec3(0.606, 0.0, 0.3), 0.05, 0.12);
  std::vector<double> t;
  std::vector<Vec3> p;
  line(0.52, 0.3, 0.1, -0.1, 0.1, 0.005, t, p);
  std::vector<fg::PlanBody> tip(1);
  tip[0].radius = 0.004;
  const fg::GuidancePlan plan({a, b}, t, p, tip);
  ASSERT_EQ(plan.detours().size(), 1u);
  const auto& d = plan.detours()[0];
  ASSERT_TRUE(d.open);
  EXPECT_LT(d.offset.x(), 0.01) << d.offset.transpose();
  EXPECT_EQ(plan.residual_conflicts(), 0);
  const fg::GuidancePlan alone({a}, t, p, tip);
  EXPECT_GT(alone.detours()[0].offset.x(), 0.0);  // without the neighbour: the +x side
  // A point tip (radius 0) fits the 6 mm gap, and with no margin the plan takes it: the gap
  // is open geometry, the barrier rows keep the clearance.
  const fg::GuidancePlan point({a, b}, t, p, std::vector<fg::PlanBody>(1));
  EXPECT_GT(point.detours()[0].offset.x(), 0.0);
}

TEST(GuidancePlan, ProfileIsSmoothAndZeroAwayFromDetours) {
  // Two plates 0.3 m apart along the path, on opposite sides of it: two detours (or one
  // joined transition between them), each clear; o is C1 with do/dt its derivative, and 0 at
  // both ends of the reference.
  const fg::SuperEllipsoid a = plate(Vec3(0.5, 0.15, 0.3), 0.05, 0.05), b = plate(Vec3(0.54, -0.15, 0.3), 0.05, 0.05);
  std::vector<double> t;
  std::vector<Vec3> p;
  line(0.52, 0.3, 0.4, -0.4, 0.1, 0.005, t, p);
  const fg::GuidancePlan plan({a, b}, t, p, std::vector<fg::PlanBody>(1));
  ASSERT_EQ(plan.detours().size(), 2u);
  EXPECT_GT(plan.detours()[0].offset.x(), 0.0);  // plate a: the +x rim is nearer
  EXPECT_LT(plan.detours()[1].offset.x(), 0.0);  // plate b: the -x rim
  EXPECT_EQ(plan.residual_conflicts(), 0);
  Vec3 o, od;
  plan.offset(t.front(), o, od);
  EXPECT_EQ(o.norm(), 0.0);
  plan.offset(t.back(), o, od);
  EXPECT_EQ(o.norm(), 0.0);
  const double h = 1e-5;
  double worst_rate = 0.0, worst_jump = 0.0;
  for (double s = 0.0; s < t.back(); s += 0.0013) {
    Vec3 o0, o1, d0, d1;
    plan.offset(s, o0, d0);
    plan.offset(s + h, o1, d1);
    worst_rate = std::max(worst_rate, ((o1 - o0) / h - d0).norm());
    worst_jump = std::max(worst_jump, (d1 - d0).norm());
  }
  EXPECT_LT(worst_rate, 1e-3);  // do/dt is the derivative (finite difference, h = 1e-5 s)
  EXPECT_LT(worst_jump, 1e-3);  // and continuous
}

TEST(GuidancePlan, ClockWaitsForTheTipAndNeverRunsBackwards) {
  const fg::SuperEllipsoid se = plate(Vec3(0.5, 0.0, 0.3), 0.05, 0.05);
  std::vector<double> t;
  std::vector<Vec3> p;
  line(0.52, 0.3, 0.1, -0.1, 0.1, 0.005, t, p);
  fg::GuidancePlanOptions o;
  const fg::GuidancePlan plan({se}, t, p, std::vector<fg::PlanBody>(1), o);
  std::size_t cursor = 0;
  double prev = -1.0;
  // A tip stuck at the start: the clock stops at lead.
  for (double s = 0.0; s < 1.0; s += 0.01) {
    const double te = plan.clock(s, p.front(), cursor);
    EXPECT_LE(te, s);
    EXPECT_GE(te, prev);
    prev = te;
  }
  EXPECT_NEAR(prev, o.lead, 1e-12);
  // A tip on the planned path: the clock is the time.
  cursor = 0;
  for (std::size_t i = 0; i < t.size(); i += 7) {
    Vec3 off, od;
    plan.offset(t[i], off, od);
    EXPECT_NEAR(plan.clock(t[i], p[i] + off, cursor), t[i], 1e-12);
  }
}

TEST(GuidancePlan, FilterFliesThePlannedDetour) {
  // Point robot through the plate's +x half: reaches the goal, never inside, peak lateral
  // deviation within 1 cm of the planned shift, no reversal.
  const fg::SuperEllipsoid se = plate(Vec3(0.5, 0.0, 0.3), 0.05, 0.05);
  fg::Reference ref;
  for (int k = 0; k <= 200; ++k) {
    const double s = k / 200.0;
    ref.t.push_back(2.0 * s);
    ref.x.push_back(0.52);
    ref.y.push_back(0.1 - 0.2 * s);
    ref.z.push_back(0.3);
  }
  fg::PointRobot robot;
  fg::FilterOptions opt;
  const fg::FilterResult r = fg::run_filter({se}, ref, "ref", robot, opt);
  const fg::Metrics m = fg::compute_metrics(r, opt.goal_tolerance);
  ASSERT_EQ(r.detours.size(), 1u);
  EXPECT_TRUE(m.collision_free);
  EXPECT_TRUE(m.task_done);
  EXPECT_EQ(m.lateral_reversals, 0);
  EXPECT_NEAR(m.peak_lateral, r.detours[0].shift, 0.01);
  EXPECT_LT(m.detour_length, 0.05);
}

}  // namespace

// plot_arm.hpp and arm_pose.hpp: the capsule ray against sphere tracing, the poses read from a
// table through a caller's kinematics (and refused when the tool does not match), and the
// ray-cast picture's pixels: the capsule where PanelMap puts it, seen through the envelope.
#include "plot/plot_arm.hpp"

#include <gtest/gtest.h>

#include <random>

#include "../src/ortho_render.hpp"
#include "formats/error.hpp"
#include "plot/plot_endoscope.hpp"
#include "plot_test_util.hpp"

namespace fg {
namespace {

double segment_distance(const Capsule& c, const Eigen::Vector3d& x) {
  const Eigen::Vector3d ba = c.b - c.a;
  const double s = ba.squaredNorm() > 0 ? std::clamp((x - c.a).dot(ba) / ba.squaredNorm(), 0.0, 1.0) : 0.0;
  return (x - (c.a + s * ba)).norm();
}

// Sphere tracing along o + s d (steps never cross the surface): the first hit within 5 m, or a
// value >= 5 for a miss.
double sphere_trace(const Capsule& c, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double s = 0;
  for (int i = 0; i < 10000 && s < 5; ++i) {
    const double g = segment_distance(c, o + s * d) - c.radius;
    if (g < 1e-12) break;
    s += g;
  }
  return s;
}

TEST(RayCapsule, AgreesWithSphereTracing) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int hits = 0;
  for (int k = 0; k < 2000; ++k) {
    Capsule c{"c", Eigen::Vector3d(U(rng), U(rng), U(rng)) * 0.2, Eigen::Vector3d(U(rng), U(rng), U(rng)) * 0.2,
              0.02 + 0.1 * std::abs(U(rng))};
    if (k % 7 == 0) c.b = c.a + Eigen::Vector3d(0, 0, 0.1);  // some rays along the axis below
    const Eigen::Vector3d o = Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized() * 2.0;
    Eigen::Vector3d d = (Eigen::Vector3d(U(rng), U(rng), U(rng)) * 0.3 - o).normalized();
    if (k % 7 == 0) {
      d = -Eigen::Vector3d::UnitZ();
      const Eigen::Vector3d o2 = c.a + Eigen::Vector3d(U(rng), U(rng), 0) * 0.1 + Eigen::Vector3d(0, 0, 2);
      const double t = plot::ray_capsule(c, o2, d);
      const double s = sphere_trace(c, o2, d);
      if (s < 5) {
        ++hits;
        EXPECT_NEAR(t, s, 1e-9);
      } else {
        EXPECT_LT(t, 0.0);
      }
      continue;
    }
    const double t = plot::ray_capsule(c, o, d);
    const double s = sphere_trace(c, o, d);
    if (s < 5) {
      ++hits;
      EXPECT_NEAR(t, s, 1e-8) << k;
    } else {
      EXPECT_LT(t, 0.0) << k;
    }
  }
  EXPECT_GT(hits, 300);  // the test saw both hits and misses
  EXPECT_LT(hits, 1900);
}

// A two-joint "arm" for the table tests: tip at (q1, q2, 0.3), a shaft 0.1 m up from it.
ArmKinematics toy_arm(double length = 0.1) {
  return [length](const std::vector<double>& q, ArmPose& p) {
    p.tip = Eigen::Vector3d(q[0], q[1], 0.3);
    p.tool_axes = Eigen::Matrix3d::Identity();
    p.tool_axes.col(2) = -Eigen::Vector3d::UnitZ();
    p.tool_axes.col(1) = -Eigen::Vector3d::UnitY();
    p.bodies = {Capsule{"tool", p.tip + Eigen::Vector3d(0, 0, length), p.tip, 0.004},
                Capsule{"link", p.tip + Eigen::Vector3d(0, 0, length), p.tip + Eigen::Vector3d(0.1, 0, length), 0.03}};
  };
}

Table toy_table(int n) {
  Table t;
  t.columns = {"t", "x", "y", "z", "q1", "q2", "h_body_min", "body"};
  for (int i = 0; i < n; ++i) {
    const double x = 0.4 + 0.01 * i, y = 0.05 * std::sin(0.3 * i);
    t.rows.push_back({0.1 * i, x, y, 0.3, x, y, 1.0 + i, static_cast<double>(i % 2)});
  }
  return t;
}

TEST(ArmPoses, RowsKinematicsAndChecks) {
  const Table t = toy_table(11);
  const std::vector<ArmPose> p = arm_poses(t, 3, toy_arm(), "a.csv");
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0].row, 0u);
  EXPECT_EQ(p[1].row, 5u);
  EXPECT_EQ(p[2].row, 10u);
  EXPECT_DOUBLE_EQ(p[1].t, 0.5);
  EXPECT_DOUBLE_EQ(p[1].h_body_min, 6.0);
  EXPECT_EQ(p[1].nearest_body, 1);
  EXPECT_EQ(p[2].bodies.size(), 2u);
  EXPECT_EQ(frame_rows(11, 1), std::vector<std::size_t>{5});
  // A time window: frames spread over the rows inside it only (t = 0.1 i here).
  EXPECT_EQ(frame_rows(t, 3, TimeWindow{0.25, 0.75}, "a.csv"), (std::vector<std::size_t>{3, 5, 7}));
  const std::vector<ArmPose> w = arm_poses(t, 2, toy_arm(), "a.csv", TimeWindow{0.5, 1e9});
  EXPECT_EQ(w[0].row, 5u);
  EXPECT_EQ(w[1].row, 10u);
  EXPECT_THROW(frame_rows(t, 3, TimeWindow{2.0, 3.0}, "a.csv"), InputError);
  EXPECT_THROW(frame_rows(t, 3, TimeWindow{0.7, 0.2}, "a.csv"), std::invalid_argument);
  EXPECT_EQ(joint_columns(t), 2);
  // A kinematics whose tip misses x,y,z (another tool) is refused, naming the row.
  Table off = t;
  off.rows[5][1] += 1e-3;
  try {
    arm_poses(off, 3, toy_arm(), "a.csv");
    FAIL() << "tip mismatch accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("a.csv: row 6"), std::string::npos) << e.what();
  }
  Table noq = t;
  noq.columns[4] = "a";
  EXPECT_THROW(arm_poses(noq, 3, toy_arm(), "a.csv"), InputError);
  EXPECT_THROW(arm_poses(t, 0, toy_arm(), "a.csv"), std::invalid_argument);
  EXPECT_THROW(arm_poses(t, 3, ArmKinematics{}, "a.csv"), std::invalid_argument);
  Table empty = t;
  empty.rows.clear();
  EXPECT_THROW(arm_poses(empty, 3, toy_arm(), "a.csv"), InputError);
}

TEST(EndoscopeShots, ToolAxisFromQElseVelocity) {
  Table t = toy_table(11);
  const EndoscopeShots a = endoscope_shots(t, 4, toy_arm(), "a.csv");
  ASSERT_TRUE(a.from_q);
  ASSERT_EQ(a.shots.size(), 4u);
  for (const EndoscopeShot& s : a.shots) EXPECT_EQ(s.camera.forward, -Eigen::Vector3d::UnitZ());  // the tool z axis
  EXPECT_EQ(a.shots[3].camera.position, Eigen::Vector3d(t.rows[10][1], t.rows[10][2], 0.3));
  // Without q columns (a point-robot run): along the velocity (a one-sided difference at row 0).
  for (auto& r : t.rows) r.resize(4);
  t.columns.resize(4);
  const EndoscopeShots b = endoscope_shots(t, 2, toy_arm(), "a.csv");
  EXPECT_FALSE(b.from_q);
  const Eigen::Vector3d step(t.rows[1][1] - t.rows[0][1], t.rows[1][2] - t.rows[0][2], 0.0);
  EXPECT_LT((b.shots[0].camera.forward.normalized() - step.normalized()).norm(), 1e-12);
}

TEST(PlotArm, CapsuleSeenWhereThePanelSaysAndThroughTheEnvelope) {
  const Table t = toy_table(11);
  std::vector<ArmPose> poses = arm_poses(t, 2, toy_arm(), "a.csv");
  // A flat super-ellipsoid above the link of the first pose (which lies at z = 0.4), so the top
  // view sees the link through it; none above the second pose's link.
  SuperEllipsoid se;
  se.center = poses[0].bodies[1].a + Eigen::Vector3d(0.05, 0, 0.1);
  se.semi_axes = Eigen::Vector3d(0.02, 0.02, 0.01);
  se.exponent = 2;
  PlotArmOptions opt;
  const Figure f = plot_arm({se}, tip_path(t, "a.csv"), poses, opt);
  test::dump("plot_arm", f.image);
  ASSERT_EQ(f.panels.size(), 8u);
  // A point on the link's axis 10 mm from the shaft (inside the close-up, clear of the path).
  const Eigen::Vector3d mid1 = poses[1].bodies[1].a + Eigen::Vector3d(0.01, 0, 0);
  // Looking down on the horizontal link's top: its normal faces the viewer, the full colour.
  EXPECT_TRUE(test::close_color(f.image.at(f.panel("top1").pixel(mid1)[0], f.panel("top1").pixel(mid1)[1]),
                                opt.link_color, 3));
  const Eigen::Vector2i under = f.panel("top0").pixel(se.center);
  const Color seen = f.image.at(under[0], under[1]);
  const double a = opt.envelope_alpha;
  const Color want{static_cast<std::uint8_t>(std::lround((1 - a) * opt.link_color.r + a * opt.envelope_color.r)),
                   static_cast<std::uint8_t>(std::lround((1 - a) * opt.link_color.g + a * opt.envelope_color.g)),
                   static_cast<std::uint8_t>(std::lround((1 - a) * opt.link_color.b + a * opt.envelope_color.b))};
  EXPECT_TRUE(test::close_color(seen, want, 3)) << int(seen.r) << " " << int(seen.g) << " " << int(seen.b);
  // In the front view the super-ellipsoid is beside the link, not in front: the link untinted.
  const Eigen::Vector2i side = f.panel("front0").pixel(poses[0].bodies[1].a + Eigen::Vector3d(0.02, 0, 0));
  EXPECT_TRUE(test::close_color(f.image.at(side[0], side[1]), opt.link_color, 3));
  // Deterministic.
  EXPECT_EQ(encode_png(plot_arm({se}, tip_path(t, "a.csv"), poses, opt).image), encode_png(f.image));
  poses[0].row = 99;
  EXPECT_THROW(plot_arm({se}, tip_path(t, "a.csv"), poses, opt), std::invalid_argument);
  EXPECT_THROW(plot_arm({se}, tip_path(t, "a.csv"), {}, opt), std::invalid_argument);
}

}  // namespace
}  // namespace fg

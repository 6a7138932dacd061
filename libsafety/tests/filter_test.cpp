// Filter core: barrier rows against finite differences, the point robot against its closed
// form, the clearance set against sampled distances, and HOCBF / FG-HOCBF runs through an
// obstacle checked by an independent re-simulation of the held forces at fine resolution.
#include "safety/filter.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "formats/error.hpp"
#include "safety/metrics.hpp"
#include "safety/point_robot.hpp"

namespace {

fg::SuperEllipsoid plate(double n = 2.0) {
  fg::SuperEllipsoid se;
  se.center = Eigen::Vector3d(0.5, 0.0, 0.3);
  se.semi_axes = Eigen::Vector3d(0.04, 0.03, 0.005);
  se.exponent = n;
  // tilt the plate a little
  se.rotation = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  return se;
}

fg::Reference line(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double T, int n = 200) {
  fg::Reference r;
  for (int i = 0; i <= n; ++i) {
    const double u = static_cast<double>(i) / n;
    const Eigen::Vector3d p = a + u * (b - a);
    r.t.push_back(u * T);
    r.x.push_back(p.x());
    r.y.push_back(p.y());
    r.z.push_back(p.z());
  }
  return r;
}

TEST(Barrier, RowMatchesFiniteDifferences) {
  std::mt19937_64 g(5);
  std::normal_distribution<double> N(0.0, 1.0);
  for (fg::BarrierForm form : {fg::BarrierForm::sigma, fg::BarrierForm::radial}) {
    for (int k = 0; k < 50; ++k) {
      const fg::SuperEllipsoid se = plate(1.0 + (k % 3));
      fg::TipState tip;
      tip.position = se.center + 0.06 * Eigen::Vector3d(N(g), N(g), N(g));
      tip.velocity = 0.3 * Eigen::Vector3d(N(g), N(g), N(g));
      tip.drift = Eigen::Vector3d(N(g), N(g), N(g));
      Eigen::Matrix3d Q = Eigen::Matrix3d::Random();
      tip.B = Q * Q.transpose() + 0.5 * Eigen::Matrix3d::Identity();
      const Eigen::Vector3d F(N(g), N(g), N(g));
      fg::BarrierOptions bo;
      bo.form = form;
      const auto row = fg::barrier_row(se, tip, 0.0, bo);
      const Eigen::Vector3d acc = tip.drift + tip.B * F;
      auto h = [&](double t) {
        const Eigen::Vector3d p = tip.position + tip.velocity * t + 0.5 * acc * t * t;
        return form == fg::BarrierForm::sigma ? se.sigma(p) : se.radial(p);
      };
      // Richardson-extrapolated central differences along the constant-acceleration path.
      const double e = 1e-4;
      auto d1 = [&](double s) { return (h(s) - h(-s)) / (2 * s); };
      auto d2 = [&](double s) { return (h(s) - 2 * h(0) + h(-s)) / (s * s); };
      const double hd = (4 * d1(e / 2) - d1(e)) / 3;
      const double hdd = (4 * d2(e / 2) - d2(e)) / 3;
      const double psi2 = hdd + (bo.alpha1 + bo.alpha2) * hd + bo.alpha1 * bo.alpha2 * h(0);
      EXPECT_NEAR(row.h, h(0), 1e-14 * (1 + std::abs(h(0))));  // to rounding (one power per axis)
      EXPECT_NEAR(row.hd, hd, 1e-7 * (1 + std::abs(hd)));
      EXPECT_NEAR(row.psi2_free + row.a.dot(F), psi2, 1e-5 * (1 + std::abs(psi2)));
    }
  }
}

TEST(PointRobot, ExactZeroOrderHold) {
  fg::PointRobot r({2.0});
  r.reset(Eigen::Vector3d(1, 2, 3));
  const Eigen::Vector3d F(1.0, -2.0, 0.5);
  for (int i = 0; i < 10; ++i) r.step(F, 0.01);
  const double T = 0.1;
  // closed form of constant acceleration F/m from rest
  EXPECT_LE((r.tip().position - (Eigen::Vector3d(1, 2, 3) + 0.5 * F / 2.0 * T * T)).norm(), 1e-14);
  EXPECT_LE((r.tip().velocity - F / 2.0 * T).norm(), 1e-14);
  EXPECT_LE((r.tip().B - Eigen::Matrix3d::Identity() / 2.0).norm(), 0.0);
  EXPECT_THROW(fg::PointRobot({0.0}), std::invalid_argument);
}

// Distance from p to the surface of se, by dense sampling of directions from the center and
// bisection along each ray (independent of the gauge argument in barrier.hpp).
double distance_to_surface(const fg::SuperEllipsoid& se, const Eigen::Vector3d& p, int n = 200) {
  double best = 1e9;
  for (int i = 0; i <= n; ++i) {
    const double th = M_PI * i / n;
    for (int j = 0; j < 2 * n; ++j) {
      const double ph = M_PI * j / n;
      const Eigen::Vector3d d(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
      double lo = 0, hi = 1.0;
      while (se.sigma(se.center + se.rotation * (hi * d)) < 0) hi *= 2;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (se.sigma(se.center + se.rotation * (mid * d)) < 0 ? lo : hi) = mid;
      }
      best = std::min(best, (se.center + se.rotation * (lo * d) - p).norm());
    }
  }
  return best;
}

TEST(Barrier, ClearanceSetIsConservativeAndAdditiveGrowthIsNot) {
  const double m = 0.004;
  for (double n : {1.0, 1.5, 3.0}) {
    fg::SuperEllipsoid se = plate(n);
    se.semi_axes = Eigen::Vector3d(0.05, 0.002, 0.03);
    const fg::SuperEllipsoid grown = fg::clearance_superellipsoid(se, m);
    // Points on the grown surface (bisection along rays) are at least m from the original.
    std::mt19937_64 g(3);
    std::normal_distribution<double> N(0.0, 1.0);
    for (int k = 0; k < 12; ++k) {
      const Eigen::Vector3d d = Eigen::Vector3d(N(g), N(g), N(g)).normalized();
      double lo = 0, hi = 1.0;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (grown.sigma(grown.center + mid * d) < 0 ? lo : hi) = mid;
      }
      const Eigen::Vector3d p = grown.center + hi * d;
      EXPECT_GE(distance_to_surface(se, p, 60), m * (1 - 1e-3)) << "n = " << n;
    }
  }
  // Counterexample: an ellipse (1, 0.01) with semi-axes grown by 0.1 comes closer than 0.1 to
  // the original (scan of the grown boundary against a dense parametrisation of the original).
  double worst = 1e9;
  for (int i = 0; i <= 400; ++i) {
    const double u = 0.5 * M_PI * i / 400;
    const Eigen::Vector2d q(1.1 * std::cos(u), 0.11 * std::sin(u));
    double d = 1e9;
    for (int j = 0; j <= 20000; ++j) {
      const double w = 0.5 * M_PI * j / 20000;
      d = std::min(d, (q - Eigen::Vector2d(std::cos(w), 0.01 * std::sin(w))).norm());
    }
    worst = std::min(worst, d);
  }
  EXPECT_LT(worst, 0.1 * 0.95);
}

// Re-simulates the recorded forces on a fresh point robot with 200 exact substeps per period
// and returns the smallest sigma seen (independent of the filter's Hermite check).
double resimulated_min_sigma(const std::vector<fg::SuperEllipsoid>& env, const fg::FilterResult& r, double dt,
                             double mass) {
  fg::PointRobot pr({mass});
  pr.reset(r.samples.front().p);
  double m = 1e9;
  for (std::size_t k = 0; k + 1 < r.samples.size(); ++k) {
    for (int j = 0; j < 200; ++j) {
      pr.step(r.samples[k].force, dt / 200);
      for (const auto& se : env) m = std::min(m, se.sigma(pr.tip().position));
    }
    EXPECT_LE((pr.tip().position - r.samples[k + 1].p).norm(), 1e-9);
  }
  return m;
}

TEST(Filter, HocbfKeepsThePlateOutsideAtAndBetweenSamples) {
  for (fg::BarrierForm form : {fg::BarrierForm::sigma, fg::BarrierForm::radial}) {
    for (auto method : {fg::FilterMethod::hocbf, fg::FilterMethod::fg_hocbf}) {
      const std::vector<fg::SuperEllipsoid> env = {plate()};
      const Eigen::Vector3d n = env[0].rotation.col(2);
      const Eigen::Vector3d ref_start = env[0].center + 0.1 * n + Eigen::Vector3d(0.003, 0.002, 0),
                            ref_end = env[0].center - 0.1 * n;
      const auto ref = line(ref_start, ref_end, 1.0);
      fg::PointRobot robot;
      fg::FilterOptions opt;
      opt.method = method;
      opt.barrier.form = form;
      opt.guidance_mode = fg::GuidanceMode::paper;  // eq. 18's events (the plan: guidance_plan_test)
      const auto r = fg::run_filter(env, ref, "ref.csv", robot, opt);
      ASSERT_EQ(r.samples.size(), 1001u);
      double hmin = 1e9, hb = 1e9;
      for (const auto& s : r.samples) {
        hmin = std::min(hmin, s.h_min);
        hb = std::min(hb, s.h_min_between);
        EXPECT_NEAR(s.h_min, env[0].sigma(s.p), 1e-15);
      }
      EXPECT_GE(hmin, 0.0);
      EXPECT_GE(hb, 0.0);
      EXPECT_GE(resimulated_min_sigma(env, r, 1e-3, 1.0), 0.0);
      EXPECT_EQ(r.infeasible_steps, 0);
      // the reference goes through: the filter must have deviated from it
      double dev = 0;
      for (const auto& s : r.samples) dev = std::max(dev, (s.p - s.p_ref).norm());
      EXPECT_GT(dev, 0.005);
      // Classical HOCBF stalls in front of the plate (deadlock on a head-on approach);
      // FG-HOCBF is guided around it along X~ and ends behind (F_a until the robot has cleared
      // the plate: GuidanceEnd::cleared). The sign (GuidanceSign::score): p1 is on the +x side
      // (+0.003 m of a 0.048 m semi-axis) but the reference heads -x (0.003 of its 0.0036 m/s
      // lateral speed), so the signed eq. 18 score .5 d_x / eta_x + .5 v_x / (|v_x| + |v_y|) is
      // negative.
      const double zend = env[0].local(r.samples.back().p).z();
      if (method == fg::FilterMethod::hocbf) {
        EXPECT_GT(zend, 0.0);
        EXPECT_TRUE(r.events.empty());
      } else {
        EXPECT_LT(zend, 0.0);
        ASSERT_EQ(r.events.size(), 1u);
        EXPECT_TRUE(r.events[0].guided);
        EXPECT_EQ(r.events[0].axis, 0);
        const fg::SuperEllipsoid J = env[0].enlarged(0.5, 0.2);
        const Eigen::Vector3d d = J.local(r.events[0].p1),
                              vl = J.rotation.transpose() * (ref_end - ref_start);
        const double score =
            0.5 * d.x() / J.semi_axes.x() + 0.5 * vl.x() / (std::abs(vl.x()) + std::abs(vl.y()));
        EXPECT_LT(score, 0.0);
        EXPECT_EQ(r.events[0].sign, -1.0);
        EXPECT_GT(r.events[0].t2, r.events[0].t1);
      }
      std::printf("form %d method %s: min sigma %.3g between %.3g detour %.4f m, events %zu\n",
                  static_cast<int>(form), fg::to_string(method), hmin, hb, dev, r.events.size());
    }
  }
}

// sigma of the same double point in long double: the oracle for the rounding of sigma.
long double sigma_long(const fg::SuperEllipsoid& se, const Eigen::Vector3d& p) {
  long double lv = 0.0L;
  for (int i = 0; i < 3; ++i) {
    long double q = 0.0L;
    for (int r = 0; r < 3; ++r)
      q += static_cast<long double>(se.rotation(r, i)) * (static_cast<long double>(p[r]) - se.center[r]);
    lv += std::pow(std::fabs(q / se.semi_axes[i]), 2.0L * se.exponent);
  }
  return lv - 1.0L;
}

TEST(Barrier, SigmaToleranceBoundsRoundingOnTheSurfaceAndNoRealIntrusion) {
  // Points as close to the surface as doubles allow (c + R (s .* y), ||y||_2n = 1): the
  // computed sigma lies within sigma_tolerance of the long-double sigma of the same point,
  // and points 1 nm inside along the normal are beyond the tolerance.
  std::mt19937_64 g(17);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> N(0.0, 1.0);
  double worst_ratio = 0.0, largest_tol = 0.0;
  int rounding_negative = 0;
  for (int k = 0; k < 2000; ++k) {
    fg::SuperEllipsoid se;
    se.center = Eigen::Vector3d(0.3 + 0.4 * U(g), -0.3 + 0.6 * U(g), 0.1 + 0.4 * U(g));
    se.semi_axes = Eigen::Vector3d(0.01 + 0.07 * U(g), 0.01 + 0.07 * U(g), 0.001 + 0.009 * U(g));
    se.exponent = 1.0 + 2.0 * U(g);
    se.rotation = Eigen::Quaterniond(N(g), N(g), N(g), N(g)).normalized().toRotationMatrix();
    Eigen::Vector3d y(N(g), N(g), N(g));
    double l = 0.0;
    for (int i = 0; i < 3; ++i) l += std::pow(std::abs(y[i]), 2.0 * se.exponent);
    y /= std::pow(l, 1.0 / (2.0 * se.exponent));
    const Eigen::Vector3d p = se.center + se.rotation * se.semi_axes.cwiseProduct(y);
    const double sig = se.sigma(p), tol = fg::sigma_tolerance(se, p);
    const double err = std::abs(static_cast<double>(static_cast<long double>(sig) - sigma_long(se, p)));
    worst_ratio = std::max(worst_ratio, err / tol);
    largest_tol = std::max(largest_tol, tol);
    if (sig < 0.0) ++rounding_negative;
    const Eigen::Vector3d inside = p - 1e-9 * se.gradient(p).normalized();
    EXPECT_LT(se.sigma(inside), -fg::sigma_tolerance(se, inside)) << k;
  }
  std::printf(
      "rounding error / tolerance: max %.3g; largest tolerance %.3g; %d of 2000 surface points have sigma < "
      "0\n",
      worst_ratio, largest_tol, rounding_negative);
  EXPECT_LE(worst_ratio, 1.0);
  EXPECT_GT(rounding_negative, 100);  // the case the tolerance is for does occur
  EXPECT_LT(largest_tol, 1e-9);
}

TEST(Filter, VerdictToleratesRoundingOnTheBoundaryButNotIntrusion) {
  // (1) HOCBF on the point robot driven head-on into the plate with stiff class-K gains
  // (alpha 100/s) and margin_floor 0: the steady state h = margin / (a1 a2) is 0, so the tip
  // settles exactly on the boundary and sigma is rounding noise of both signs. Safe.
  fg::SuperEllipsoid flat = plate();
  flat.rotation.setIdentity();  // testdata/filter/plate.json
  const std::vector<fg::SuperEllipsoid> env = {flat};
  fg::Reference ref = line(Eigen::Vector3d(0.503, 0.002, 0.4), Eigen::Vector3d(0.503, 0.002, 0.2), 1.0, 100);
  ref.t.push_back(2.0);  // hold the far point for 1 s
  ref.x.push_back(ref.x.back());
  ref.y.push_back(ref.y.back());
  ref.z.push_back(ref.z.back());
  fg::FilterOptions opt;
  opt.method = fg::FilterMethod::hocbf;
  opt.margin_floor = 0.0;
  opt.barrier.alpha1 = opt.barrier.alpha2 = 100.0;
  opt.speed_limit = 0.0;
  fg::PointRobot robot;
  const fg::FilterResult r = fg::run_filter(env, ref, "ref.csv", robot, opt);
  int negative = 0;
  for (const auto& s : r.samples) {
    EXPECT_FALSE(s.enters) << "t = " << s.t << ", sigma " << s.h_min;
    if (s.h_min < 0.0 || s.h_min_between < 0.0) ++negative;
  }
  EXPECT_LT(std::abs(r.samples.back().h_min), 1e-10);  // on the boundary
  EXPECT_GT(negative, 0);                              // and rounding took it below 0
  const fg::Metrics m = fg::compute_metrics(r);
  EXPECT_LT(m.min_sigma_between, 0.0);
  EXPECT_TRUE(m.safe);
  EXPECT_EQ(m.entering_samples, 0);

  // (2) A start point exactly on the surface whose computed sigma is negative by rounding is
  // accepted (the same tolerance as the verdict), and resting there is safe.
  std::mt19937_64 g(5);
  std::normal_distribution<double> N(0.0, 1.0);
  Eigen::Vector3d p0;
  double s0 = 1.0;
  while (!(s0 < 0.0)) {
    Eigen::Vector3d y(N(g), N(g), N(g));
    y /= std::pow(std::pow(y.x(), 4) + std::pow(y.y(), 4) + std::pow(y.z(), 4), 0.25);  // n = 2
    p0 = env[0].center + env[0].rotation * env[0].semi_axes.cwiseProduct(y);
    s0 = env[0].sigma(p0);
  }
  const fg::Reference rest = line(p0, p0, 0.1, 2);
  fg::PointRobot robot2;
  fg::FilterResult r2;
  ASSERT_NO_THROW(r2 = fg::run_filter(env, rest, "rest.csv", robot2, opt));
  EXPECT_LT(r2.samples.front().h_min, 0.0);
  EXPECT_TRUE(fg::compute_metrics(r2).safe);

  // (3) Real intrusion: APF with a repulsion too weak to stop the tip (no guarantee) enters.
  opt.method = fg::FilterMethod::apf;
  opt.apf.gain = 1e-9;
  fg::PointRobot robot3;
  const fg::FilterResult r3 = fg::run_filter(env, ref, "ref.csv", robot3, opt);
  const fg::Metrics m3 = fg::compute_metrics(r3);
  std::printf(
      "on the boundary: %d samples below 0, min sigma %.3g, safe; start sigma %.3g; intrusion: min sigma "
      "%.3g, "
      "%ld entering samples\n",
      negative, m.min_sigma_between, s0, m3.min_sigma_between, m3.entering_samples);
  EXPECT_FALSE(m3.safe);
  EXPECT_GT(m3.entering_samples, 0);
  EXPECT_LT(m3.enter_depth, -1e-6);
}

TEST(Guidance, DirectionOfEq18ByHand) {
  fg::SuperEllipsoid J;  // axis-aligned judgment set, normal = z (shortest)
  J.semi_axes = Eigen::Vector3d(0.1, 0.05, 0.01);
  fg::GuidanceEvent ev;
  // p1 - p0 = (0.02, -0.02, 0.01), v1 = (1, 3, -10): L_x = .5*.02/.1 + .5*1/4 = 0.225,
  // L_y = .5*.02/.05 + .5*3/4 = 0.575 -> axis y, sign of -0.02 -> -Y~.
  fg::guidance_direction(J, Eigen::Vector3d(0.02, -0.02, 0.01), Eigen::Vector3d(1, 3, -10), 0.5, ev);
  EXPECT_NEAR(ev.L[0], 0.225, 1e-15);
  EXPECT_NEAR(ev.L[1], 0.575, 1e-15);
  EXPECT_EQ(ev.L[2], 0.0);
  EXPECT_EQ(ev.axis, 1);
  EXPECT_EQ(ev.sign, -1.0);
  EXPECT_LE((ev.direction_a - Eigen::Vector3d(0, -1, 0)).norm(), 1e-15);
  // beta = 1: position only -> x (0.2) vs y (0.4): still y; beta = 0: velocity only -> y.
  fg::guidance_direction(J, Eigen::Vector3d(0.05, 0.0, 0.01), Eigen::Vector3d(1, 0, -10), 1.0, ev);
  EXPECT_EQ(ev.axis, 0);
  EXPECT_EQ(ev.sign, 1.0);
}

TEST(Guidance, SigmoidForceAndOncePerSuperellipsoid) {
  fg::SuperEllipsoid se;
  se.semi_axes = Eigen::Vector3d(0.1, 0.05, 0.01);
  fg::GuidanceOptions o;
  fg::ForceGuidance g({se}, o);
  // Reference along -z through the set; the "robot" stays far away (never enters J).
  const Eigen::Vector3d far(1, 1, 1), v(0, 0, -0.1);
  Eigen::Vector3d F;
  double t = 0;
  for (; t < 1.0; t += 1e-3) {
    F = g.update(t, Eigen::Vector3d(0.01, 0.0, 0.05 - 0.1 * t), v, far);
    if (!g.events().empty()) break;
  }
  ASSERT_EQ(g.events().size(), 1u);
  const double t1 = g.events()[0].t1;
  EXPECT_NEAR(g.events()[0].theta_deg, 180.0, 1e-9);
  EXPECT_EQ(F.norm(), 0.0);  // eq. 19 at t = 0
  F = g.update(t1 + 0.1, Eigen::Vector3d(0.01, 0.0, 0.0), v, far);
  EXPECT_NEAR(F.x(), o.eta_a * (2.0 / (1.0 + std::exp(-o.tau * 0.1)) - 1.0), 1e-12);
  // Re-entering later does not create a second event (Remark 3).
  for (double s = 0; s < 5; s += 0.01) g.update(t1 + 0.2 + s, Eigen::Vector3d(0.01, 0, std::cos(s)), v, far);
  EXPECT_EQ(g.events().size(), 1u);
}

TEST(Filter, RejectsBadReferences) {
  const std::vector<fg::SuperEllipsoid> env = {plate()};
  fg::PointRobot robot;
  auto expect_msg = [&](const fg::Reference& ref, const std::string& what) {
    try {
      fg::run_filter(env, ref, "ref.csv", robot);
      ADD_FAILURE() << "no error for " << what;
    } catch (const fg::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  auto ref = line(Eigen::Vector3d(0.3, 0, 0.3), Eigen::Vector3d(0.3, 0.1, 0.3), 1.0, 10);
  auto bad = ref;
  bad.t[3] = bad.t[2];
  expect_msg(bad, "row 4: t not strictly increasing");
  bad = ref;
  bad.x[5] = std::nan("");
  expect_msg(bad, "row 6: value is not finite");
  bad = ref;
  bad.x[5] += 0.5;
  expect_msg(bad, "row 6: jump the robot cannot follow");
  bad = line(env[0].center, Eigen::Vector3d(0.3, 0.1, 0.3), 1.0, 10);
  expect_msg(bad, "row 1: start point");
}

}  // namespace

// Two overlapping super-ellipsoids make one plate (normal z): the reference meets the right one
// left of its centre, so the element rule points at the seam (-x) while the nearer rim of the
// plate is +x. Hand computation: n = 2, judgment semi-axes x 1.2 -> 0.054, the plate spans
// x in [-0.094, 0.094] at y = z = 0; p1 at x = 0.02: 0.074 to the +x rim, 0.114 to the -x rim.
TEST(Guidance, SignTowardsTheNearerRimOfTheSurfaceAndEndWhenPassed) {
  fg::SuperEllipsoid a, b;
  a.semi_axes = b.semi_axes = Eigen::Vector3d(0.045, 0.06, 0.005);
  a.center = Eigen::Vector3d(-0.04, 0, 0);
  b.center = Eigen::Vector3d(0.04, 0, 0);
  const Eigen::Vector3d v(0, 0, -0.1);
  for (auto sign : {fg::GuidanceSign::surface_rim, fg::GuidanceSign::element}) {
    fg::GuidanceOptions o;
    o.sign = sign;
    o.end = fg::GuidanceEnd::passed;
    fg::ForceGuidance g({a, b}, o);
    const Eigen::Vector3d front(0.02, 0, 0.05);  // the robot waits in front of the plate
    for (double t = 0; t < 1.0 && g.events().size() < 2; t += 1e-3)
      g.update(t, Eigen::Vector3d(0.02, 0, 0.05 - 0.1 * t), v, front);
    ASSERT_GE(g.events().size(), 1u);
    const fg::GuidanceEvent& ev = g.events()[0];
    EXPECT_EQ(ev.superellipsoid, 1);
    EXPECT_EQ(ev.axis, 0);
    if (sign == fg::GuidanceSign::element) {
      EXPECT_EQ(ev.sign, -1.0);
      continue;
    }
    EXPECT_EQ(ev.sign, 1.0);
    EXPECT_NEAR(ev.rim_plus, 0.074, 5e-4 + 1e-12);
    EXPECT_NEAR(ev.rim_minus, 0.114, 5e-4 + 1e-12);
    EXPECT_EQ(ev.eta_a, o.eta_a);  // rim_stiffness off: the paper's fixed bound
    const double t1 = ev.t1;
    // passed: beside the rim but still in front -> F_a continues; behind the plate -> it ends.
    Eigen::Vector3d F = g.update(t1 + 0.5, Eigen::Vector3d(0.02, 0, -0.01), v, Eigen::Vector3d(0.1, 0, 0.02));
    EXPECT_GT(F.x(), 0.9 * o.eta_a);
    EXPECT_LT(g.events()[0].t2, 0.0);
    F = g.update(t1 + 0.6, Eigen::Vector3d(0.02, 0, -0.02), v, Eigen::Vector3d(0.1, 0, -0.001));
    EXPECT_NEAR(g.events()[0].t2, t1 + 0.6, 1e-12);
    EXPECT_LE((g.events()[0].direction_b - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
    EXPECT_EQ(F.x(), 0.0);  // F_a off; F_b starts at 0 (eq. 19 at t = 0)
  }
}

TEST(Guidance, ScoreSignByHandAndClearedEnd) {
  // One plate, normal z, semi-axes of J = (0.06, 0.036, 0.0075). The reference meets J at
  // p1 = (0.012, 0, .) moving (-0.06, 0, -0.1): eq. 18 picks x (L_x = .5 .012/.06 + .5 = 0.6),
  // and the signed score .5 (.012/.06) + .5 (-.06/.06) = -0.4 < 0 chooses -x although p1 is on
  // the +x side (element and surface_rim would say +x).
  fg::SuperEllipsoid se;
  se.semi_axes = Eigen::Vector3d(0.05, 0.03, 0.005);
  fg::GuidanceOptions o;  // defaults: score, cleared
  ASSERT_EQ(o.sign, fg::GuidanceSign::score);
  ASSERT_EQ(o.end, fg::GuidanceEnd::cleared);
  fg::ForceGuidance g({se}, o);
  const Eigen::Vector3d v(-0.06, 0, -0.1);
  const Eigen::Vector3d front(0.012, 0, 0.05);
  double t = 0;
  for (; t < 1.0 && g.events().empty(); t += 1e-3)
    g.update(t, Eigen::Vector3d(0.012, 0, 0.03) + t * v, v, front);
  ASSERT_EQ(g.events().size(), 1u);
  const fg::GuidanceEvent& ev = g.events()[0];
  ASSERT_TRUE(ev.guided);
  EXPECT_EQ(ev.axis, 0);
  EXPECT_EQ(ev.sign, -1.0);
  EXPECT_LE((ev.direction_a - Eigen::Vector3d(-1, 0, 0)).norm(), 1e-12);
  // cleared: beside the rim and past the mid-plane but within J's half-thickness 0.0075 ->
  // F_a continues; beyond it -> F_a ends.
  Eigen::Vector3d F = g.update(t + 0.5, Eigen::Vector3d(0, 0, -0.01), v, Eigen::Vector3d(-0.07, 0, -0.005));
  EXPECT_LT(F.x(), -0.9 * o.eta_a);
  EXPECT_LT(g.events()[0].t2, 0.0);
  g.update(t + 0.6, Eigen::Vector3d(0, 0, -0.02), v, Eigen::Vector3d(-0.07, 0, -0.008));
  EXPECT_NEAR(g.events()[0].t2, t + 0.6, 1e-12);
}

TEST(Guidance, RimStiffnessScalesTheBoundOfFa) {
  fg::SuperEllipsoid se;  // judgment set x 1.2 -> 0.06; p1 at x = 0.02: 0.04 to the +x rim
  se.semi_axes = Eigen::Vector3d(0.05, 0.05, 0.005);
  fg::GuidanceOptions o;
  o.rim_stiffness = 400.0;
  o.rim_margin = 0.01;
  fg::ForceGuidance g({se}, o);
  for (double t = 0; t < 1.0 && g.events().empty(); t += 1e-3)
    g.update(t, Eigen::Vector3d(0.02, 0, 0.05 - 0.1 * t), Eigen::Vector3d(0, 0, -0.1),
             Eigen::Vector3d(0.02, 0, 0.05));
  ASSERT_EQ(g.events().size(), 1u);
  EXPECT_EQ(g.events()[0].sign, 1.0);
  EXPECT_NEAR(g.events()[0].rim_plus, 0.04, 5e-4 + 1e-12);
  EXPECT_NEAR(g.events()[0].eta_a, 400.0 * (g.events()[0].rim_plus + 0.01), 1e-12);  // 20 N < 40 N
  const double t1 = g.events()[0].t1;
  const Eigen::Vector3d F = g.update(t1 + 0.1, Eigen::Vector3d(0.02, 0, 0), Eigen::Vector3d(0, 0, -0.1),
                                     Eigen::Vector3d(0.02, 0, 0.05));
  EXPECT_NEAR(F.x(), g.events()[0].eta_a * (2.0 / (1.0 + std::exp(-o.tau * 0.1)) - 1.0), 1e-12);
}

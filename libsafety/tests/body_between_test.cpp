// The verdict's between-sample check of the bodies (sample_verifier.hpp BodyVerifier): the
// motion bound of a capsule's axis (body_axis_radii, JointHermite::variation) against forward
// kinematics at random joint-space paths, a body that passes through a thin envelope strictly
// between two clear samples, a slow motion certified by the bound with no evaluation, and the
// exact (GJK) segment distance behind the report's clearance_exact.
#include "../src/sample_verifier.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "geometry/clearance.hpp"
#include "geometry/tessellate.hpp"
#include "safety/metrics.hpp"
#include "safety/segment_sigma.hpp"

namespace {

fg::FilterSample sample(double t, const fg::Vector7d& q, const fg::Vector7d& dq) {
  fg::FilterSample s;
  s.t = t;
  s.q = q;
  s.dq = dq;
  return s;
}

// A small thin plate (n = 2) centred on the tool's axis point 9 cm below the flange at q, its
// thin axis along that point's velocity under dq (the direction the tool crosses it).
fg::SuperEllipsoid plate_across(const fg::FrankaModel& model, const fg::Vector7d& q, const fg::Vector7d& dq) {
  fg::FrankaFrames fr;
  fg::franka_frames(model, q, fr);
  const Eigen::Vector3d p = fr.point(8, Eigen::Vector3d(0, 0, 0.09));
  const Eigen::Vector3d v = fg::point_jacobian(fr, 8, p) * dq;
  fg::SuperEllipsoid se;
  se.center = p;
  const Eigen::Vector3d n = v.normalized();
  const Eigen::Vector3d a = n.unitOrthogonal(), b = n.cross(a);
  se.rotation.col(0) = a;
  se.rotation.col(1) = b;
  se.rotation.col(2) = n;
  se.semi_axes = Eigen::Vector3d(0.01, 0.01, 0.001);
  se.exponent = 2.0;
  return se;
}

TEST(BodyBetween, MotionBoundHoldsAgainstForwardKinematics) {
  const fg::FrankaModel model = fg::make_franka_model();
  const std::vector<fg::BodyCapsule> caps = fg::franka_body_capsules(0.1, 0.004);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> N(0.0, 1.0);
  fg::FrankaFrames f0, f1, fa, fb;
  double worst = 0.0;  // largest displacement / bound seen
  long checked = 0;
  for (int t = 0; t < 300; ++t) {
    fg::Vector7d q0, q1, dq0, dq1;
    // periods from 1 ms (the filter's) to 0.2 s, joint steps from tiny to large
    const double dt = t % 3 == 0 ? 1e-3 : 0.2 * U(rng);
    const double step = std::pow(10.0, -4.0 + 3.5 * U(rng));
    for (int j = 0; j < 7; ++j) {
      q0[j] = model.q_ready[j] + 0.8 * N(rng);
      q1[j] = q0[j] + step * N(rng);
      dq0[j] = (step / dt) * N(rng);  // tangents that overshoot
      dq1[j] = (step / dt) * N(rng);
    }
    const fg::JointHermite h(q0, dq0, q1, dq1, dt);
    fg::franka_frames(model, q0, f0);
    fg::franka_frames(model, q1, f1);
    double tv[7];
    for (int j = 0; j < 7; ++j) {
      tv[j] = h.variation(j, 0.0, 1.0);
      double fine = 0.0;  // the variation sampled finely never exceeds the bound
      for (int i = 0; i < 1000; ++i) fine += std::abs(h.at(j, (i + 1) / 1000.0) - h.at(j, i / 1000.0));
      ASSERT_LE(fine, tv[j]) << "joint " << j + 1;
    }
    for (const fg::BodyCapsule& cap : caps) {
      double R[7];
      fg::body_axis_radii(f0, f1, cap, tv, R);
      for (int r = 0; r < 5; ++r) {
        double ua = U(rng), ub = U(rng);
        if (r == 0) ua = 0.0, ub = 1.0;
        if (ua > ub) std::swap(ua, ub);
        fg::franka_frames(model, h.at(ua), fa);
        fg::franka_frames(model, h.at(ub), fb);
        double bound = 0.0;
        for (int j = 0; j < 7; ++j) bound += R[j] * h.variation(j, ua, ub);
        for (double s : {0.0, 0.25, 0.5, 0.9, 1.0}) {
          const Eigen::Vector3d local = cap.a + s * (cap.b - cap.a);
          const double moved = (fb.point(cap.frame, local) - fa.point(cap.frame, local)).norm();
          ASSERT_LE(moved, bound) << cap.name << " trial " << t << " u " << ua << ".." << ub;
          if (bound > 1e-9) worst = std::max(worst, moved / bound);
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 10000);
  EXPECT_GT(worst, 0.3);  // not vacuous: the bound is within a few times the motion somewhere
}

TEST(BodyBetween, PassThroughBetweenClearSamplesIsCaught) {
  const fg::FrankaModel model = fg::make_franka_model();
  fg::FilterOptions opt;  // check_substeps 10
  const double dt = 1e-3;
  // Joint 1 turns in one period at a constant rate (the Hermite is then linear) so that the
  // plate's centre sweeps 3 cm across the tool's axis: a 2 mm plate, 10 mm thick grown by the
  // tool's 4 mm radius, crossed between u = 1/3 and 2/3.
  fg::FrankaFrames fr;
  fg::franka_frames(model, model.q_ready, fr);
  const double r1 = Eigen::Vector3d(fr.point(8, Eigen::Vector3d(0, 0, 0.09)) - fr.o[1]).head<2>().norm();
  fg::Vector7d dq = fg::Vector7d::Zero();
  dq[0] = 0.03 / r1 / dt;
  const fg::Vector7d qm = model.q_ready, q0 = qm - 0.5 * dt * dq, q1 = qm + 0.5 * dt * dq;
  const std::vector<fg::SuperEllipsoid> env = {plate_across(model, qm, dq)};
  fg::BodyVerifier bv(env, model, opt, 0.004);
  fg::FilterResult res;
  const std::vector<fg::BodyCapsule>& caps = bv.rows().capsules();
  for (const auto& c : caps) res.body_names.push_back(c.name);
  fg::FilterSample a = sample(0.5, q0, dq), b = sample(0.5 + dt, q1, dq);
  bv.check(nullptr, dt, a, res);
  bv.check(&a, dt, b, res);
  // Both samples clear, every body, and by more than rounding.
  EXPECT_FALSE(a.body_inside);
  EXPECT_GT(a.h_body_min, 0.1);
  EXPECT_GT(b.h_body_min, 0.1);
  ASSERT_GT(res.body_clearance[0], 0.005);
  // The period is caught: the tool, the plate, inside from u = 0.4 (10 mm / 30 mm each side).
  EXPECT_TRUE(b.body_inside);
  EXPECT_EQ(b.body_inside_capsule, 0);
  EXPECT_EQ(b.body_inside_superellipsoid, 0);
  EXPECT_EQ(res.body_inside_samples[0], 1);
  EXPECT_EQ(res.body_inside_between[0], 1);
  EXPECT_EQ(res.body_first_inside_superellipsoid[0], 0);
  EXPECT_NEAR(res.body_first_inside_t[0], 0.5 + 0.4 * dt, 1e-12);
  EXPECT_LT(res.body_clearance_between[0], 0.0);
  EXPECT_GT(bv.between_evaluations(), 0);
  for (std::size_t c = 1; c < caps.size(); ++c) EXPECT_EQ(res.body_inside_samples[c], 0) << caps[c].name;
  // ... and the verdict says so.
  res.samples = {a, b};
  for (fg::FilterSample* s : {&res.samples[0], &res.samples[1]}) s->h_min = s->h_min_between = 1.0;
  const fg::Metrics m = fg::compute_metrics(res, 1e-3);
  EXPECT_FALSE(m.collision_free);
  const std::string why = fg::verdict_message(m, res, false);
  EXPECT_NE(why.find("tool inside the envelope grown by its radius at t = 0.5004 s (1 samples, 1 of them only between"),
            std::string::npos)
      << why;
  const nlohmann::json j = fg::metrics_json(m, res, opt);
  EXPECT_EQ(j["bodies"]["tool"]["inside_between"], 1);
  EXPECT_EQ(j["bodies"]["tool"]["first_inside_superellipsoid"], 0);
  EXPECT_LT(j["bodies"]["tool"]["clearance_between"].get<double>(), 0.0);
}

TEST(BodyBetween, SlowMotionIsCertifiedWithoutEvaluations) {
  const fg::FrankaModel model = fg::make_franka_model();
  fg::FilterOptions opt;
  const double dt = 1e-3;
  // The same plate, approached at 0.02 rad/s on joint 1 (about 1 cm/s at the tool) for 0.5 s,
  // stopping 6 mm short of the grown plate.
  fg::Vector7d dir = fg::Vector7d::Zero();
  dir[0] = 1.0;
  const std::vector<fg::SuperEllipsoid> env = {plate_across(model, model.q_ready, dir)};
  fg::BodyVerifier bv(env, model, opt, 0.004);
  fg::FilterResult res;
  fg::FrankaFrames fr;
  fg::franka_frames(model, model.q_ready, fr);
  const double r1 = Eigen::Vector3d(fr.point(8, Eigen::Vector3d(0, 0, 0.09)) - fr.o[1]).head<2>().norm();
  const double rate = 0.02, q_end = -0.011 / r1;  // 11 mm before the centre, 6 mm before the grown plate
  std::vector<fg::FilterSample> s;
  for (int k = 0; k <= 500; ++k) {
    fg::Vector7d q = model.q_ready, dq = rate * dir;
    q[0] += q_end - rate * dt * (500 - k);
    s.push_back(sample(k * dt, q, dq));
  }
  for (std::size_t k = 0; k < s.size(); ++k) bv.check(k ? &s[k - 1] : nullptr, dt, s[k], res);
  EXPECT_EQ(bv.between_evaluations(), 0);
  EXPECT_EQ(res.body_inside_samples[0], 0);
  EXPECT_EQ(res.body_inside_between[0], 0);
  // Certified clear throughout, less than the samples' bound by at most the last period's reach
  // (about 10 um at the tool).
  EXPECT_GT(res.body_clearance_between[0], 0.0);
  EXPECT_LE(res.body_clearance_between[0], res.body_clearance[0]);
  EXPECT_GT(res.body_clearance_between[0], res.body_clearance[0] - 2e-5);
  for (std::size_t c = 0; c < res.body_clearance.size(); ++c)
    EXPECT_LE(res.body_clearance_between[c], res.body_clearance[c]);
}

TEST(BodyBetween, SegmentDistanceByGjkMatchesClosedFormAndBruteForce) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0), S(0.005, 0.05);
  // A sphere: |centre to segment| - r.
  for (int k = 0; k < 50; ++k) {
    fg::SuperEllipsoid b;
    b.center = Eigen::Vector3d(U(rng), U(rng), U(rng)) * 0.05;
    b.semi_axes.setConstant(0.02);
    const Eigen::Vector3d p0 = Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized() * 0.1, p1 = p0 + 0.1 * Eigen::Vector3d(U(rng), U(rng), U(rng));
    const fg::ClearanceResult r = fg::segment_superellipsoid_clearance(p0, p1, b);
    const double truth = fg::point_segment_distance(b.center, p0, p1) - 0.02;
    if (truth <= 1e-9) continue;
    ASSERT_EQ(r.status, fg::ClearanceResult::Status::separated) << k;
    EXPECT_LE(r.lower_bound, truth + 1e-12);
    EXPECT_NEAR(r.lower_bound, truth, 1e-9);
  }
  // Plates and boxes (n up to 4): the lower bound never above sampled point pairs' distances,
  // within their spacing of them, and never below the gauge bound (g - 1) s_min.
  int separated = 0;
  for (int k = 0; k < 30; ++k) {
    fg::SuperEllipsoid b;
    b.rotation = Eigen::Quaterniond(U(rng), U(rng), U(rng), U(rng)).normalized().toRotationMatrix();
    b.semi_axes = Eigen::Vector3d(S(rng), S(rng), 0.002);
    b.exponent = 1.0 + k % 4;
    const Eigen::Vector3d p0 = Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized() * 0.06;
    const Eigen::Vector3d p1 = p0 + 0.08 * Eigen::Vector3d(U(rng), U(rng), U(rng));
    const fg::ClearanceResult r = fg::segment_superellipsoid_clearance(p0, p1, b);
    if (r.status != fg::ClearanceResult::Status::separated) continue;
    ++separated;
    const fg::TriangleMesh m = fg::tessellate(b, 4);
    double bf = 1e9;
    for (int i = 0; i <= 2000; ++i) {
      const Eigen::Vector3d p = p0 + (i / 2000.0) * (p1 - p0);
      for (const auto& q : m.vertices) bf = std::min(bf, (p - q).norm());
    }
    EXPECT_LE(r.lower_bound, bf + 1e-12) << k;
    EXPECT_GT(r.lower_bound, bf - 0.004) << k;  // tessellation level 4 of a <= 5 cm body
    EXPECT_GE(r.lower_bound + 1e-12, fg::segment_distance_lower_bound(b, p0, p1)) << k;
  }
  EXPECT_GT(separated, 15);
}

TEST(BodyBetween, ExactClearanceAtTheWorstSampleIsAtLeastTheBound) {
  const fg::FrankaModel model = fg::make_franka_model();
  fg::FilterOptions opt;
  fg::Vector7d dir = fg::Vector7d::Zero();
  dir[0] = 1.0;
  const std::vector<fg::SuperEllipsoid> env = {plate_across(model, model.q_ready, dir)};
  fg::BodyVerifier bv(env, model, opt, 0.004);
  fg::FilterResult res;
  std::vector<fg::FilterSample> s;
  for (int k = 0; k <= 20; ++k) {
    fg::Vector7d q = model.q_ready;
    q[0] += -0.1 + 0.002 * k;
    s.push_back(sample(k * 1e-3, q, 2.0 * dir));
  }
  for (std::size_t k = 0; k < s.size(); ++k) bv.check(k ? &s[k - 1] : nullptr, 1e-3, s[k], res);
  bv.finish(res);
  ASSERT_EQ(res.body_clearance_exact.size(), res.body_clearance.size());
  for (std::size_t c = 0; c < res.body_clearance.size(); ++c) {
    EXPECT_GE(res.body_clearance_exact[c], res.body_clearance[c] - 1e-12) << c;
    EXPECT_GE(res.body_clearance_exact_t[c], 0.0);
  }
  EXPECT_DOUBLE_EQ(res.body_clearance_exact_t[0], 0.02);  // the tool is nearest at the last sample
}

}  // namespace

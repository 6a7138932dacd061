// FrankaRobot's tracking of a rest-to-rest move under eq. 20's nominal force: what the tip's lag
// is made of. An out-and-back move (6 cm along -z in 1.2 s, mean 0.05 m/s, back at once), as an
// inspection approach without a dwell at its target; the shortfall is how far the tip's path
// stays from the turn point. Variants (run with --gtest_filter=FrankaTracking.* to see the
// table): the plant without joint friction, and the nominal torque with the friction model
// added (tau_f(dq), the plant's own model), with the reference acceleration fed forward
// (Lambda a_ref), with the tip's bias (-Lambda dJ dq) and both, and with Lambda (a_ref - drift),
// the filter's feed-forward (franka_controller.hpp). Then through the filter: the same move with
// and without a dwell at its turn gives the same path within 1 mm.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <cstdio>

#include "safety/filter.hpp"
#include "safety/franka_robot.hpp"
#include "safety/nominal.hpp"
#include "plate_scene.hpp"

namespace fg {
namespace {

struct Variant {
  const char* name;
  bool plant_friction = true;
  bool friction_ff = false;  // tau_f(dq) in the nominal torque
  bool accel_ff = false;     // Lambda a_ref in the nominal force
  bool bias_ff = false;      // -Lambda dJ dq in the nominal force
  bool drift_ff = false;     // -Lambda drift: every term of the closed loop's drift
};

struct Tracking {
  double shortfall = 0.0;  // m: closest approach of the tip to the turn point
  double max_error = 0.0;  // m: largest |p - p_ref|
};

// Min-jerk out and back: p_ref, v_ref, a_ref at t (s).
void reference(double t, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double T, Eigen::Vector3d& p,
               Eigen::Vector3d& v, Eigen::Vector3d& acc) {
  const bool back = t > T;
  const double u = std::min(1.0, (back ? t - T : t) / T);
  const double s = u * u * u * (10 - 15 * u + 6 * u * u);
  const double ds = 30 * u * u * (1 - u) * (1 - u) / T, dds = 60 * u * (1 - u) * (1 - 2 * u) / (T * T);
  const Eigen::Vector3d d = back ? Eigen::Vector3d(a - b) : Eigen::Vector3d(b - a);
  p = (back ? b : a) + s * d;
  v = ds * d;
  acc = dds * d;
}

Tracking track(const Variant& var) {
  FrankaRobotOptions ro;
  ro.friction = var.plant_friction;
  FrankaRobot r(ro);
  const Eigen::Vector3d a(0.55, 0.0, 0.32), b(0.55, 0.0, 0.26);
  const double T = 1.2, dt = 1e-3;
  r.reset(a);
  Tracking out;
  out.shortfall = INFINITY;
  for (int k = 0; k < static_cast<int>(std::lround(3.0 * T / dt)); ++k) {
    Eigen::Vector3d p, v, acc;
    reference(k * dt, a, b, T, p, v, acc);
    const TipState& ts = r.tip();
    Eigen::Vector3d F = nominal_force(p, v, ts.position, ts.velocity);  // eq. 20
    const Eigen::Matrix3d Lambda = ts.B.inverse();                      // the tip's inertia
    if (var.accel_ff) F += Lambda * acc;
    if (var.bias_ff) F -= Lambda * r.state().dJdq.head<3>();
    if (var.drift_ff) F -= Lambda * ts.drift;
    Vector7d tau = r.command(F);
    if (var.friction_ff) tau += r.model().friction(r.state().dq);
    r.apply_torque(tau, dt);
    out.shortfall = std::min(out.shortfall, (r.tip().position - b).norm());
    reference((k + 1) * dt, a, b, T, p, v, acc);
    out.max_error = std::max(out.max_error, (r.tip().position - p).norm());
  }
  return out;
}

}  // namespace

TEST(FrankaTracking, WhatTheLagIsMadeOf) {
  const Variant variants[] = {
      {"eq. 20 as is", true, false, false, false},
      {"plant without friction", false, false, false, false},
      {"+ tau_f(dq)", true, true, false, false},
      {"+ Lambda a_ref", true, false, true, false},
      {"+ tau_f + Lambda a_ref", true, true, true, false},
      {"+ tau_f + Lambda (a_ref - dJ dq)", true, true, true, true},
      {"+ Lambda (a_ref - drift)", true, false, true, false, true},
      {"+ Lambda (a_ref - drift), no plant friction", false, false, true, false, true},
  };
  std::printf("| nominal | shortfall at the turn (mm) | largest tracking error (mm) |\n|---|---|---|\n");
  Tracking base, all;
  for (const Variant& v : variants) {
    const Tracking t = track(v);
    std::printf("| %s | %.3f | %.3f |\n", v.name, 1e3 * t.shortfall, 1e3 * t.max_error);
    if (&v == &variants[0]) base = t;
    if (&v == &variants[5]) all = t;
  }
  EXPECT_GT(base.shortfall, all.shortfall);
}

namespace {

// The out-and-back move above as a 100 Hz reference, `dwell` s at rest at the turn.
Reference out_and_back(double dwell) {
  const Eigen::Vector3d a(0.55, 0.0, 0.32), b(0.55, 0.0, 0.26);
  const double T = 1.2;
  Reference ref;
  auto row = [&](double t, const Eigen::Vector3d& p) {
    ref.t.push_back(t);
    ref.x.push_back(p.x());
    ref.y.push_back(p.y());
    ref.z.push_back(p.z());
  };
  double t = 0.0;
  const int n = static_cast<int>(std::lround(T * 100));
  for (int k = 0; k < n; ++k, t += 0.01) {
    const double u = static_cast<double>(k) / n, s = u * u * u * (10 - 15 * u + 6 * u * u);
    row(t, a + s * (b - a));
  }
  for (int k = 0; k < std::max(1, static_cast<int>(std::lround(dwell * 100))); ++k, t += 0.01) row(t, b);
  for (int k = 1; k <= n + 50; ++k, t += 0.01) {
    const double u = std::min(1.0, static_cast<double>(k) / n), s = u * u * u * (10 - 15 * u + 6 * u * u);
    row(t, b + s * (a - b));
  }
  return ref;
}

// The largest distance from a sample's tip of P to the polyline of Q's tips.
double path_distance(const FilterResult& P, const FilterResult& Q) {
  double worst = 0.0;
  for (const FilterSample& s : P.samples) {
    double best = INFINITY;
    for (std::size_t i = 0; i + 1 < Q.samples.size(); ++i) {
      const Eigen::Vector3d A = Q.samples[i].p, AB = Q.samples[i + 1].p - A;
      const double u = AB.squaredNorm() > 0 ? std::clamp((s.p - A).dot(AB) / AB.squaredNorm(), 0.0, 1.0) : 0.0;
      best = std::min(best, (A + u * AB - s.p).norm());
    }
    worst = std::max(worst, best);
  }
  return worst;
}

}  // namespace

TEST(FrankaTracking, FilterPathWithADwellAtTheTurnIsThePathWithout) {
  // A plate far from the move (the rows never act): the filter's nominal alone.
  const SuperEllipsoid se = fg_test::plate(Eigen::Vector3d(0.3, 0.3, 0.3), 0.02, 0.02);
  FilterOptions opt;
  opt.method = FilterMethod::hocbf;
  FrankaRobot r1, r2;
  const FilterResult a = run_filter({se}, out_and_back(0.0), "a", r1, opt);
  const FilterResult b = run_filter({se}, out_and_back(2.0), "b", r2, opt);
  const double ab = path_distance(a, b), ba = path_distance(b, a);
  std::printf("path without -> with the dwell %.4f mm, with -> without %.4f mm\n", 1e3 * ab, 1e3 * ba);
  EXPECT_LT(std::max(ab, ba), 1e-3);
}

}  // namespace fg

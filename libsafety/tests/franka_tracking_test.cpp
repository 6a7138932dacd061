// FrankaRobot's tracking of a rest-to-rest move under eq. 20's nominal force: what the tip's lag
// is made of. An out-and-back move (6 cm along -z in 1.2 s, mean 0.05 m/s, back at once), as an
// inspection approach without a dwell at its target; the shortfall is how far the tip's path
// stays from the turn point. Variants (run with --gtest_filter=FrankaTracking.* to see the
// table): the plant without joint friction, and the nominal torque with the friction model
// added (tau_f(dq), the plant's own model), with the reference acceleration fed forward
// (Lambda a_ref), with the tip's bias (-Lambda dJ dq) and both, and with Lambda (a_ref - drift),
// which also cancels the orientation PD's pull on the tip, and FrankaRobot::decoupled_command
// (--tracking decoupled: 6-D inverse dynamics). docs/filter.md has the table.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <cstdio>

#include "safety/franka_robot.hpp"
#include "safety/nominal.hpp"

namespace fg {
namespace {

struct Variant {
  const char* name;
  bool plant_friction = true;
  bool friction_ff = false;  // tau_f(dq) in the nominal torque
  bool accel_ff = false;     // Lambda a_ref in the nominal force
  bool bias_ff = false;      // -Lambda dJ dq in the nominal force
  bool drift_ff = false;     // -Lambda drift: every term of the closed loop's drift
  bool decoupled = false;    // FrankaRobot::decoupled_command (--tracking decoupled)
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
    Vector7d tau = var.decoupled ? r.decoupled_command(F, acc) : r.command(F);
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
      {"decoupled (6-D inverse dynamics, a_ref)", true, false, false, false, false, true},
  };
  std::printf("| nominal | shortfall at the turn (mm) | largest tracking error (mm) |\n|---|---|---|\n");
  Tracking base, all, decoupled;
  for (const Variant& v : variants) {
    const Tracking t = track(v);
    std::printf("| %s | %.3f | %.3f |\n", v.name, 1e3 * t.shortfall, 1e3 * t.max_error);
    if (&v == &variants[0]) base = t;
    if (&v == &variants[5]) all = t;
    if (v.decoupled) decoupled = t;
  }
  EXPECT_GT(base.shortfall, all.shortfall);
  EXPECT_LT(decoupled.shortfall, 0.05e-3);
  EXPECT_LT(decoupled.max_error, 0.05e-3);
}

}  // namespace fg

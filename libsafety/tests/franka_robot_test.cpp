// FrankaRobot: the closed-loop affine model xdd = drift + B F against finite differences of
// simulated steps, IK resets, the controller holding the tool vertical, clamping, determinism.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "formats/error.hpp"
#include "safety/franka_ik.hpp"
#include "safety/franka_robot.hpp"

namespace fg {
namespace {

// Tip and tool angular acceleration of a simulated step of length dt from (q, dq) under the joint
// torque torque(r) held over it, by Richardson extrapolation of forward differences of the tip
// velocity and the tool's angular velocity at dt and 2 dt (error O(dt^2)).
template <class Torque>
void simulated_accelerations(FrankaRobot& r, const Vector7d& q, const Vector7d& dq, const Torque& torque, double dt,
                             Eigen::Vector3d& acc, Eigen::Vector3d& alpha) {
  Eigen::Vector3d a[2], w[2];
  for (int k = 0; k < 2; ++k) {
    r.set_state(q, dq);
    const Eigen::Vector3d v0 = r.tip().velocity, w0 = r.state().J.bottomRows<3>() * r.state().dq;
    r.apply_torque(torque(r), (k + 1) * dt);
    a[k] = (r.tip().velocity - v0) / ((k + 1) * dt);
    w[k] = (r.state().J.bottomRows<3>() * r.state().dq - w0) / ((k + 1) * dt);
  }
  acc = 2.0 * a[0] - a[1];
  alpha = 2.0 * w[0] - w[1];
}

// The tip's acceleration under the task-space controller's torque for F (FrankaRobot::step).
Eigen::Vector3d simulated_acceleration(FrankaRobot& r, const Vector7d& q, const Vector7d& dq,
                                       const Eigen::Vector3d& F, double dt) {
  Eigen::Vector3d acc, alpha;
  simulated_accelerations(r, q, dq, [&](const FrankaRobot& x) { return x.command(F); }, dt, acc, alpha);
  return acc;
}

// Angle between the tool axis and straight down (rad).
double tilt(const FrankaRobot& r) {
  const Eigen::Vector3d z = r.state().tip_rotation.col(2);
  return std::atan2(z.head<2>().norm(), -z.z());
}

struct Sample {
  Vector7d q, dq;
  Eigen::Vector3d F;
};

Sample random_sample(std::mt19937& rng, const FrankaModel& m) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Sample s;
  for (int i = 0; i < 7; ++i) {
    s.q[i] = m.q_ready[i] + 0.4 * u(rng);
    s.dq[i] = 0.5 * u(rng);
  }
  s.F = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 10.0;
  return s;
}

TEST(FrankaRobot, AffineModelPredictsSimulatedTipAcceleration) {
  FrankaRobot r;  // friction on, default gains and tool
  std::mt19937 rng(7);
  double worst = 0.0, worst_1ms = 0.0;
  for (int trial = 0; trial < 30; ++trial) {
    const Sample s = random_sample(rng, r.model());
    r.set_state(s.q, s.dq);
    const Eigen::Vector3d predicted = r.tip().drift + r.tip().B * s.F;
    ASSERT_FALSE(r.last_step_clamped());
    const Eigen::Vector3d fd = simulated_acceleration(r, s.q, s.dq, s.F, 2e-6);
    const double scale = std::max(1.0, predicted.norm());
    worst = std::max(worst, (fd - predicted).norm() / scale);
    // At the real 1 kHz period: the one-step forward difference, for the record.
    r.set_state(s.q, s.dq);
    const Eigen::Vector3d v0 = r.tip().velocity;
    r.step(s.F, 1e-3);
    worst_1ms = std::max(worst_1ms, ((r.tip().velocity - v0) / 1e-3 - predicted).norm() / scale);
  }
  std::printf("affine model vs simulated acceleration: %.3e (dt -> 0), %.3e (one 1 ms step)\n", worst, worst_1ms);
  EXPECT_LT(worst, 1e-6);
  EXPECT_LT(worst_1ms, 0.15);  // O(dt): the closed loop has ms-scale modes
}

TEST(FrankaRobot, BIsTheForceDerivativeOfTheSimulatedAcceleration) {
  FrankaRobot r;
  std::mt19937 rng(8);
  const Sample s = random_sample(rng, r.model());
  r.set_state(s.q, s.dq);
  const Eigen::Matrix3d B = r.tip().B;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(B);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  const Eigen::Vector3d a0 = simulated_acceleration(r, s.q, s.dq, Eigen::Vector3d::Zero(), 2e-6);
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d ai = simulated_acceleration(r, s.q, s.dq, 5.0 * Eigen::Vector3d::Unit(i), 2e-6);
    EXPECT_LT(((ai - a0) / 5.0 - B.col(i)).norm(), 1e-6 * std::max(1.0, B.norm())) << "column " << i;
  }
}

// The same under the decoupled torque for (F, a_ref).
void simulated_decoupled(FrankaRobot& r, const Sample& s, const Eigen::Vector3d& a_ref, double dt,
                         Eigen::Vector3d& acc, Eigen::Vector3d& alpha) {
  simulated_accelerations(r, s.q, s.dq, [&](const FrankaRobot& x) { return x.decoupled_command(s.F, a_ref); }, dt,
                          acc, alpha);
}

TEST(FrankaRobot, DecoupledCommandGivesTheTipTheReferenceAccelerationPlusBF) {
  // --tracking decoupled: the simulated plant (its own integration, friction on) under
  // decoupled_command(F, a_ref) accelerates the tip by a_ref + B F, and neither F nor a_ref
  // changes the tool's angular acceleration.
  FrankaRobot r;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0, worst_w = 0.0;
  for (int trial = 0; trial < 30; ++trial) {
    Sample s = random_sample(rng, r.model());
    s.dq *= 0.2;  // the orientation loop's damping (80 /s) on 0.5 rad/s would clamp the wrist's torque
    const Eigen::Vector3d a_ref(u(rng), u(rng), u(rng));
    r.set_state(s.q, s.dq);
    ASSERT_EQ(r.decoupled_weight(), 1.0);  // away from singularities: no damping
    const Eigen::Vector3d predicted = a_ref + r.tip().B * s.F;
    Eigen::Vector3d acc, alpha, acc0, alpha0;
    simulated_decoupled(r, s, a_ref, 2e-6, acc, alpha);
    ASSERT_FALSE(r.last_step_clamped());
    worst = std::max(worst, (acc - predicted).norm() / std::max(1.0, predicted.norm()));
    Sample s0 = s;
    s0.F.setZero();
    simulated_decoupled(r, s0, Eigen::Vector3d::Zero(), 2e-6, acc0, alpha0);
    worst_w = std::max(worst_w, (alpha - alpha0).norm() / std::max(1.0, alpha0.norm()));
  }
  std::printf("decoupled: tip acceleration vs a_ref + B F %.3e, angular acceleration moved by F, a_ref %.3e\n",
              worst, worst_w);
  EXPECT_LT(worst, 1e-5);
  EXPECT_LT(worst_w, 1e-5);
}

TEST(FrankaRobot, DecoupledCommandIsDampedNearSingularitiesOnly) {
  // w = 1 away from singularities: the damping changes nothing there; near one (the arm
  // stretched out, q4 -0.1 rad from the elbow's singularity) w is the smoothstep of J's smallest
  // singular value (from an SVD here) and the damped torque is smaller than the undamped one.
  std::mt19937 rng(12);
  FrankaRobotOptions undamped;
  undamped.decoupled_damping = 0.0;
  FrankaRobot r0(undamped), r1;
  const Eigen::Vector3d a_ref(0.3, -0.2, 0.1);
  for (int trial = 0; trial < 10; ++trial) {
    const Sample s = random_sample(rng, r0.model());
    r0.set_state(s.q, 0.2 * s.dq);
    r1.set_state(s.q, 0.2 * s.dq);
    ASSERT_EQ(r1.decoupled_weight(), 1.0);
    EXPECT_EQ(r0.decoupled_command(s.F, a_ref), r1.decoupled_command(s.F, a_ref));
  }
  Vector7d q = r1.model().q_ready;
  q[1] = 0.3;
  q[3] = -0.1;
  r0.set_state(q, Vector7d::Zero());
  r1.set_state(q, Vector7d::Zero());
  const Eigen::JacobiSVD<Eigen::Matrix<double, 6, 7>> svd(r1.state().J);
  const double sigma = svd.singularValues()(5);
  const FrankaRobotOptions& o = r1.options();
  const double u = std::clamp((sigma - o.decoupled_sigma_low) / (o.decoupled_sigma_high - o.decoupled_sigma_low), 0.0, 1.0);
  const Eigen::Vector3d F(5.0, -3.0, 2.0);
  const double damped = (r1.decoupled_command(F, a_ref) - r1.state().g).norm();
  const double raw = (r0.decoupled_command(F, a_ref) - r0.state().g).norm();
  std::printf("stretched arm: sigma_min(J) %.4f, weight %.4f, |tau - g| damped %.3f N m, undamped %.3f N m\n", sigma,
              r1.decoupled_weight(), damped, raw);
  EXPECT_LT(sigma, o.decoupled_sigma_high);
  EXPECT_NEAR(r1.decoupled_weight(), u * u * (3 - 2 * u), 1e-9);
  EXPECT_LT(damped, raw);
}

TEST(FrankaRobot, TheOrientationPdThroughTheWristIsFasterThanTheDecoupledLoop) {
  // Why decoupled_command has its own orientation gains: the orientation PD's moment (K_o)
  // through the wrist's inverse inertia A_oo (A = J M^-1 J^T) is a loop of sqrt(lambda_max K_o)
  // rad/s at q_ready, far above the decoupled loop's sqrt(K_a).
  FrankaRobot r;
  const Eigen::Matrix<double, 6, 6> A = r.state().J * r.mass_inverse() * r.state().J.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(A.bottomRightCorner<3, 3>());
  const double pd = std::sqrt(es.eigenvalues()(2) * r.options().orientation_stiffness);
  const double dec = std::sqrt(r.options().decoupled_orientation_stiffness);
  std::printf("orientation loop at q_ready: PD through A_oo %.0f rad/s (lambda_max %.0f), decoupled %.0f rad/s\n", pd,
              es.eigenvalues()(2), dec);
  EXPECT_GT(pd, 2.0 * dec);
}

TEST(FrankaRobot, DecoupledCommandAtRestIsTheHoldingTorque) {
  // At rest with F = 0, a_ref = 0 (the first period of a run): the same torque as the
  // task-space controller's, g(q0) with the gains ramped from zero.
  FrankaRobotOptions o;
  o.gain_ramp_time = 0.5;
  FrankaRobot r(o);
  r.reset(Eigen::Vector3d(0.5, 0.05, 0.3));
  const Vector7d a = r.decoupled_command(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_LT((a - r.state().g).norm(), 1e-9);
  EXPECT_LT((a - r.command(Eigen::Vector3d::Zero())).norm(), 1e-9);
}

TEST(FrankaRobot, NullSpacePostureDoesNotAccelerateTheTip) {
  // Dynamically consistent projection: posture gains change the joint motion, not the drift.
  FrankaRobotOptions a, b;
  a.posture_stiffness = 0.0;
  a.posture_damping = 0.0;
  b.posture_stiffness = 50.0;
  b.posture_damping = 5.0;
  FrankaRobot ra(a), rb(b);
  std::mt19937 rng(9);
  for (int trial = 0; trial < 20; ++trial) {
    const Sample s = random_sample(rng, ra.model());
    ra.set_state(s.q, s.dq);
    rb.set_state(s.q, s.dq);
    EXPECT_LT((ra.tip().drift - rb.tip().drift).norm(), 1e-8);
    EXPECT_GT((ra.command(s.F) - rb.command(s.F)).norm(), 1e-3);  // the torques do differ
  }
}

TEST(FrankaRobot, ResetPlacesTheTipWithTheToolVertical) {
  FrankaRobot r;
  const Eigen::Vector3d points[] = {{0.55, 0.2, 0.28}, {0.5, -0.3, 0.28}, {0.4, 0.0, 0.45}, {0.3, 0.15, 0.2},
                                    {0.6, 0.0, 0.1}};
  for (const auto& p : points) {
    r.reset(p);
    EXPECT_LT((r.tip().position - p).norm(), 1e-6) << p.transpose();
    EXPECT_LT(r.tip().velocity.norm(), 1e-15);
    EXPECT_LT(tilt(r), 1e-6) << "tool not vertical at " << p.transpose();
    EXPECT_LT((r.state().tip_rotation - r.orientation_target()).norm(), 1e-6);
    EXPECT_GT(r.margins().position, 0.0);
    const Eigen::VectorXd q = r.q();
    EXPECT_EQ(q.size(), 7);
  }
}

TEST(FrankaRobot, UnreachablePointThrowsInputError) {
  FrankaRobot r;
  const Eigen::Vector3d far[] = {{1.5, 0.0, 0.5}, {0.0, 0.0, -0.9}, {0.3, 0.0, 1.4}};
  for (const auto& p : far) {
    try {
      r.reset(p);
      ADD_FAILURE() << "reset succeeded at " << p.transpose();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("unreachable start point"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(r.reset(Eigen::Vector3d(NAN, 0, 0)), InputError);
  // Close to the base: a tool-vertical solution exists but breaks a joint limit.
  const FrankaIkResult ik = solve_franka_ik(r.model(), Eigen::Vector3d(0.2, 0.0, 0.1));
  EXPECT_EQ(ik.status, FrankaIkResult::Status::joint_limits);
  EXPECT_LT(ik.position_error, 1e-9);
  EXPECT_TRUE(((ik.q - r.model().q_min).array() < 0).any() || ((r.model().q_max - ik.q).array() < 0).any());
  try {
    r.reset(Eigen::Vector3d(0.2, 0.0, 0.1));
    ADD_FAILURE() << "reset succeeded near the base";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("joint limit"), std::string::npos) << e.what();
  }
}

TEST(FrankaRobot, HoldsAndMovesTheTipUnderAPdForceWithTheToolVertical) {
  FrankaRobot r;
  const Eigen::Vector3d start(0.5, 0.1, 0.3), goal(0.45, 0.05, 0.35);
  r.reset(start);
  double worst_tilt = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const Eigen::Vector3d target = k < 1000 ? start : goal;
    const TipState& t = r.tip();
    const Eigen::Vector3d F = 400.0 * (target - t.position) - 40.0 * t.velocity;
    r.step(F, 1e-3);
    if (k == 999) {
      EXPECT_LT((r.tip().position - start).norm(), 1e-3);
    }
    worst_tilt = std::max(worst_tilt, tilt(r));
  }
  EXPECT_LT((r.tip().position - goal).norm(), 2e-3);
  EXPECT_LT(worst_tilt, 0.02);
  EXPECT_EQ(r.clamped_steps(), 0);
  EXPECT_GT(r.margins().torque, 0.0);
  std::printf("PD move: final error %.3e m, max tool tilt %.3e rad\n", (r.tip().position - goal).norm(), worst_tilt);
}

TEST(FrankaRobot, TracksThePapersReferenceSpanWithinLimits) {
  // The span of the paper's simulation 2 ([0.55, 0.2, 0.28] -> [0.5, -0.3, 0.28] m) in 5 s with
  // a smoothstep profile, under a PD force: small error, tool vertical, no limit touched.
  FrankaRobot r;
  const Eigen::Vector3d a(0.55, 0.2, 0.28), b(0.5, -0.3, 0.28);
  r.reset(a);
  const double T = 5.0;
  double max_err = 0.0, max_tilt = 0.0, min_pos = INFINITY, min_vel = INFINITY, min_tau = INFINITY;
  for (int k = 0; k < 6000; ++k) {
    const double t = k * 1e-3, u = std::min(1.0, t / T);
    const Eigen::Vector3d xr = a + u * u * (3 - 2 * u) * (b - a);
    const Eigen::Vector3d vr = (t < T ? 6 * u * (1 - u) / T : 0.0) * (b - a);
    const TipState& ts = r.tip();
    r.step(400.0 * (xr - ts.position) + 40.0 * (vr - ts.velocity), 1e-3);
    max_err = std::max(max_err, (r.tip().position - xr).norm());
    max_tilt = std::max(max_tilt, tilt(r));
    const FrankaLimitMargins m = r.margins();
    min_pos = std::min(min_pos, m.position);
    min_vel = std::min(min_vel, m.velocity);
    min_tau = std::min(min_tau, m.torque);
  }
  std::printf("paper span: max error %.3e m, max tilt %.3e rad, margins q %.3f rad, dq %.3f rad/s, tau %.2f N m\n",
              max_err, max_tilt, min_pos, min_vel, min_tau);
  EXPECT_LT(max_err, 0.01);
  EXPECT_LT(max_tilt, 0.01);
  EXPECT_GT(min_pos, 0.1);
  EXPECT_GT(min_vel, 0.5);
  EXPECT_GT(min_tau, 1.0);
  EXPECT_EQ(r.clamped_steps(), 0);
}

TEST(FrankaRobot, ClampsAndCountsExcessiveTorque) {
  FrankaRobot r;
  r.reset(Eigen::Vector3d(0.5, 0.0, 0.3));
  r.step(Eigen::Vector3d(0, 0, 2000.0), 1e-3);
  EXPECT_TRUE(r.last_step_clamped());
  EXPECT_EQ(r.clamped_steps(), 1);
  EXPECT_LT(r.margins().torque, 0.0);
  const Eigen::VectorXd tau = r.tau();
  for (int i = 0; i < 7; ++i) EXPECT_LE(std::abs(tau[i]), r.model().tau_max[i]);
}

TEST(FrankaRobot, DeterministicBitForBit) {
  FrankaRobot a, b;
  a.reset(Eigen::Vector3d(0.55, 0.2, 0.28));
  b.reset(Eigen::Vector3d(0.55, 0.2, 0.28));
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d F(std::sin(0.01 * k), 2.0, -1.0);
    a.step(F, 1e-3);
    b.step(F, 1e-3);
  }
  EXPECT_EQ(a.q(), b.q());
  EXPECT_EQ(a.dq(), b.dq());
}

// mass_inverse (a hand-written Cholesky inverse) against Eigen's LU inverse of M, exactly
// symmetric, on random states.
TEST(FrankaRobot, MassInverseIsTheInverseOfM) {
  FrankaRobot r;
  std::mt19937 rng(5);
  for (int t = 0; t < 50; ++t) {
    const Sample s = random_sample(rng, r.model());
    r.set_state(s.q, s.dq);
    const Matrix7d& Mi = r.mass_inverse();
    const Matrix7d ref = r.state().M.inverse();
    EXPECT_LT((Mi - ref).norm(), 1e-12 * ref.norm()) << t;
    EXPECT_EQ(Mi, Mi.transpose());
    EXPECT_LT((r.state().M * Mi - Matrix7d::Identity()).norm(), 1e-11) << t;
  }
}

TEST(FrankaRobot, RejectsBadArguments) {
  FrankaRobot r;
  EXPECT_THROW(r.step(Eigen::Vector3d(NAN, 0, 0), 1e-3), std::invalid_argument);
  EXPECT_THROW(r.step(Eigen::Vector3d::Zero(), -1e-3), std::invalid_argument);
  FrankaRobotOptions o;
  o.orientation_damping = -1;
  EXPECT_THROW(FrankaRobot bad(o), std::invalid_argument);
}

}  // namespace
}  // namespace fg

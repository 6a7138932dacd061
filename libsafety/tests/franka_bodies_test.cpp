// franka_bodies.hpp: link frames against FrankaState's tip, point Jacobians and (dJ/dt) dq
// against finite differences of the forward kinematics, and the capsule list's arguments.
#include "safety/franka_bodies.hpp"

#include <gtest/gtest.h>

#include <random>

#include "safety/franka_state.hpp"

namespace {

fg::Vector7d random_q(const fg::FrankaModel& m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(0.1, 0.9);
  fg::Vector7d q;
  for (int i = 0; i < 7; ++i) q[i] = m.q_min[i] + U(rng) * (m.q_max[i] - m.q_min[i]);
  return q;
}

TEST(FrankaBodies, FlangeFrameCarriesTheToolTip) {
  const fg::FrankaModel m = fg::make_franka_model();
  fg::FrankaState s(m);
  fg::FrankaFrames fr;
  std::mt19937_64 rng(3);
  for (int t = 0; t < 50; ++t) {
    const fg::Vector7d q = random_q(m, rng);
    fg::update_franka_state(m, q, fg::Vector7d::Zero(), s, fg::FrankaUpdate::kinematics);
    fg::franka_frames(m, q, fr);
    EXPECT_LT((fr.point(8, m.options.tool_offset) - s.tip_position).norm(), 1e-12);
    EXPECT_LT((fr.R[8] - s.tip_rotation).cwiseAbs().maxCoeff(), 1e-12);
    // The tip Jacobian of FrankaState is the flange-fixed point's.
    EXPECT_LT((fg::point_jacobian(fr, 8, s.tip_position) - s.J.topRows<3>()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(FrankaBodies, ReadyPoseFlangeMatchesPandaMd) {
  const fg::FrankaModel m = fg::make_franka_model();
  fg::FrankaFrames fr;
  fg::franka_frames(m, m.q_ready, fr);
  EXPECT_NEAR(fr.o[8].x(), 0.306891, 1e-6);  // panda.md 1 check value
  EXPECT_NEAR(fr.o[8].y(), 0.0, 1e-6);
  EXPECT_NEAR(fr.o[8].z(), 0.590282, 1e-6);
}

TEST(FrankaBodies, JacobianAndBiasMatchFiniteDifferences) {
  const fg::FrankaModel m = fg::make_franka_model();
  std::mt19937_64 rng(5);
  std::normal_distribution<double> N(0.0, 1.0);
  fg::FrankaFrames f0, f1, f2;
  double worst_j = 0.0, worst_b = 0.0;
  for (int t = 0; t < 40; ++t) {
    const fg::Vector7d q = random_q(m, rng);
    fg::Vector7d dq;
    for (int i = 0; i < 7; ++i) dq[i] = N(rng);
    for (int f = 1; f <= 8; ++f) {
      const Eigen::Vector3d local(0.03 * N(rng), 0.03 * N(rng), 0.05 * N(rng));
      fg::franka_frames(m, q, f0);
      const Eigen::Vector3d p = f0.point(f, local);
      const auto J = fg::point_jacobian(f0, f, p);
      const double h = 1e-6;
      for (int j = 0; j < 7; ++j) {  // d p / d q_j, central
        fg::Vector7d qp = q, qm = q;
        qp[j] += h;
        qm[j] -= h;
        fg::franka_frames(m, qp, f1);
        fg::franka_frames(m, qm, f2);
        const Eigen::Vector3d fd = (f1.point(f, local) - f2.point(f, local)) / (2 * h);
        worst_j = std::max(worst_j, (fd - J.col(j)).norm());
      }
      // (dJ/dt) dq = d/ds [J(q + s dq) dq] at s = 0: the acceleration at ddq = 0.
      const double e = 1e-5;
      fg::franka_frames(m, q + e * dq, f1);
      fg::franka_frames(m, q - e * dq, f2);
      const Eigen::Vector3d fd = (fg::point_jacobian(f1, f, f1.point(f, local)) * dq -
                                  fg::point_jacobian(f2, f, f2.point(f, local)) * dq) / (2 * e);
      worst_b = std::max(worst_b, (fd - fg::point_bias_acceleration(f0, f, p, dq)).norm());
      fg::FrankaOriginVelocities fv;  // the shared-velocities overload: the same, bit for bit
      fg::franka_origin_velocities(f0, dq, fv);
      EXPECT_EQ(fg::point_bias_acceleration(f0, fv, f, p, dq), fg::point_bias_acceleration(f0, f, p, dq));
    }
  }
  std::printf("point Jacobian vs FD %.2e m/rad, bias vs FD %.2e m/s^2\n", worst_j, worst_b);
  EXPECT_LT(worst_j, 1e-8);
  EXPECT_LT(worst_b, 1e-7);
}

TEST(FrankaBodies, CapsulesAndArguments) {
  const auto caps = fg::franka_body_capsules(0.12, 0.005);
  ASSERT_EQ(caps.size(), 15u);  // the tool, then two per link 1-7 in their own frames
  EXPECT_EQ(caps[0].name, "tool");
  for (std::size_t i = 1; i < caps.size(); ++i) {
    const int link = static_cast<int>((i + 1) / 2);
    EXPECT_EQ(caps[i].frame, link);
    EXPECT_EQ(caps[i].name, "link" + std::to_string(link) + (i % 2 ? "a" : "b"));
  }
  EXPECT_EQ(caps[0].frame, 8);
  EXPECT_DOUBLE_EQ(caps[0].b.z(), 0.12);
  EXPECT_DOUBLE_EQ(caps[0].radius, 0.005);
  for (const auto& c : caps) EXPECT_GT(c.radius, 0.0);
  EXPECT_THROW(fg::franka_body_capsules(0.0, 0.004), std::invalid_argument);
  EXPECT_THROW(fg::franka_body_capsules(0.1, -0.004), std::invalid_argument);
  EXPECT_THROW(fg::franka_body_capsules(0.1, std::nan("")), std::invalid_argument);
}

}  // namespace

// FrankaModel + FrankaState against panda.json's test vectors (panda.md 5.4), finite
// differences and an independent RNE computation of M.
#include "safety/franka_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <fstream>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <nlohmann/json.hpp>
#include <random>

#include "safety/franka_state.hpp"

namespace fg {
namespace {

nlohmann::json test_vectors() {
  std::ifstream in(std::string(FG_SOURCE_DIR) + "/testdata/franka/panda.json");
  return nlohmann::json::parse(in).at("test_vectors");
}

Vector7d to7(const nlohmann::json& a) {
  Vector7d v;
  for (int i = 0; i < 7; ++i) v[i] = a[static_cast<size_t>(i)].get<double>();
  return v;
}

FrankaModel bare_arm() {
  FrankaModelOptions o;
  o.tool_mass = 0.0;
  return make_franka_model(o);
}

Vector7d random_q(const FrankaModel& m, std::mt19937& rng) {
  Vector7d q;
  for (int i = 0; i < 7; ++i) {
    std::uniform_real_distribution<double> u(m.q_min[i], m.q_max[i]);
    q[i] = u(rng);
  }
  return q;
}

Vector7d random_dq(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Vector7d v;
  for (int i = 0; i < 7; ++i) v[i] = u(rng);
  return v;
}

// The printed test vectors have 6 decimals: agree to half a unit of the last digit.
constexpr double kPrinted = 5e-7 + 1e-12;

TEST(FrankaModel, ChainShape) {
  const FrankaModel m = make_franka_model();
  EXPECT_EQ(m.n_joints, 7);
  EXPECT_EQ(m.n_segments, 9);
  EXPECT_NEAR(m.q_ready[3], -3.0 * M_PI / 4.0, 1e-15);
  EXPECT_EQ(m.tau_max[4], 12.0);
}

TEST(FrankaModel, FlangePoseAtReady) {
  FrankaModelOptions o;
  o.tool_offset.setZero();  // tip = flange
  o.tool_mass = 0.0;
  const FrankaModel m = make_franka_model(o);
  FrankaState s(m);
  update_franka_state(m, m.q_ready, Vector7d::Zero(), s);
  const auto tv = test_vectors();
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(s.tip_position[i], tv.at("flange_position_at_q_ready")[static_cast<size_t>(i)].get<double>(),
                kPrinted);
  }
  const double h = std::sqrt(0.5);
  Eigen::Matrix3d R;
  R << h, -h, 0, -h, -h, 0, 0, 0, -1;  // panda.md 1
  EXPECT_LT((s.tip_rotation - R).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(FrankaModel, ToolTipIsOffsetAlongFlangeZ) {
  const FrankaModel m = make_franka_model();  // default 0.10 m
  FrankaState s(m);
  update_franka_state(m, m.q_ready, Vector7d::Zero(), s);
  EXPECT_NEAR(s.tip_position.x(), 0.306891, kPrinted);
  EXPECT_NEAR(s.tip_position.y(), 0.0, kPrinted);
  EXPECT_NEAR(s.tip_position.z(), 0.590282 - 0.10, kPrinted);
}

TEST(FrankaModel, DynamicsTestVectorsAtReady) {
  const FrankaModel m = bare_arm();
  FrankaState s(m);
  Vector7d dq;
  for (int i = 0; i < 7; ++i) dq[i] = 0.1 * (i + 1);
  update_franka_state(m, m.q_ready, dq, s);
  const auto tv = test_vectors();
  const Vector7d g = to7(tv.at("gravity_torque_at_q_ready"));
  const Vector7d Md = to7(tv.at("mass_matrix_diagonal_at_q_ready"));
  const Vector7d cdq = to7(tv.at("coriolis_times_qdot_at_q_ready_qdot_0.1x1..7"));
  for (int i = 0; i < 7; ++i) {
    EXPECT_NEAR(s.g[i], g[i], kPrinted) << "g " << i;
    EXPECT_NEAR(s.M(i, i), Md[i], kPrinted) << "M diag " << i;
    EXPECT_NEAR(s.Cdq[i], cdq[i], kPrinted) << "C dq " << i;
  }
  EXPECT_NEAR(s.M(0, 2), tv.at("mass_matrix_02_13_at_q_ready")[0].get<double>(), kPrinted);
  EXPECT_NEAR(s.M(1, 3), tv.at("mass_matrix_02_13_at_q_ready")[1].get<double>(), kPrinted);
}

TEST(FrankaModel, ToolMassAddsGravityLoad) {
  // A 0.1 kg point-like load below the flange: joint 2's gravity torque grows by m g * lever.
  const FrankaModel bare = bare_arm();
  const FrankaModel tool = make_franka_model();
  FrankaState sb(bare), st(tool);
  update_franka_state(bare, bare.q_ready, Vector7d::Zero(), sb);
  update_franka_state(tool, tool.q_ready, Vector7d::Zero(), st);
  // Rod centre at the flange x (tool vertical at q_ready): lever about joint 2 (axis through
  // the base origin at z = 0.333, horizontal) is the horizontal distance 0.306891 m.
  EXPECT_NEAR(std::abs(st.g[1] - sb.g[1]), 0.1 * 9.81 * 0.306891, 1e-6);
  EXPECT_GT(st.M(0, 0), sb.M(0, 0));
}

TEST(FrankaModel, JacobianMatchesFiniteDifferencesOfFk) {
  const FrankaModel m = make_franka_model();
  FrankaState s(m), sp(m), sm(m);
  std::mt19937 rng(1);
  double worst = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const Vector7d q = random_q(m, rng);
    update_franka_state(m, q, Vector7d::Zero(), s, FrankaUpdate::kinematics);
    const double h = 1e-6;
    for (int j = 0; j < 7; ++j) {
      Vector7d qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      update_franka_state(m, qp, Vector7d::Zero(), sp, FrankaUpdate::kinematics);
      update_franka_state(m, qm, Vector7d::Zero(), sm, FrankaUpdate::kinematics);
      const Eigen::Vector3d dp = (sp.tip_position - sm.tip_position) / (2 * h);
      // Angular velocity from dR R^T (skew part).
      const Eigen::Matrix3d W = (sp.tip_rotation - sm.tip_rotation) / (2 * h) * s.tip_rotation.transpose();
      const Eigen::Vector3d w(0.5 * (W(2, 1) - W(1, 2)), 0.5 * (W(0, 2) - W(2, 0)),
                              0.5 * (W(1, 0) - W(0, 1)));
      worst = std::max(worst, (dp - s.J.block<3, 1>(0, j)).cwiseAbs().maxCoeff());
      worst = std::max(worst, (w - s.J.block<3, 1>(3, j)).cwiseAbs().maxCoeff());
    }
  }
  RecordProperty("max_abs_error", std::to_string(worst));
  EXPECT_LT(worst, 1e-8);
}

TEST(FrankaModel, JacobianDerivativeMatchesFiniteDifferenceAlongDq) {
  const FrankaModel m = make_franka_model();
  FrankaState s(m), sp(m), sm(m);
  std::mt19937 rng(2);
  double worst = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const Vector7d q = random_q(m, rng);
    const Vector7d dq = random_dq(rng, 1.5);
    update_franka_state(m, q, dq, s);
    const double h = 1e-6;  // seconds along q(t) = q + t dq
    update_franka_state(m, q + h * dq, dq, sp, FrankaUpdate::kinematics);
    update_franka_state(m, q - h * dq, dq, sm, FrankaUpdate::kinematics);
    const Eigen::Vector<double, 6> fd = (sp.J - sm.J) / (2 * h) * dq;
    worst = std::max(worst, (fd - s.dJdq).cwiseAbs().maxCoeff() / std::max(1.0, fd.cwiseAbs().maxCoeff()));
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(FrankaModel, MassMatrixSymmetricPositiveDefiniteAndEqualsRneColumns) {
  const FrankaModel m = make_franka_model();
  FrankaState s(m);
  // Independent oracle: column j of M is RNE inverse dynamics with ddq = e_j, dq = 0, no gravity.
  KDL::ChainIdSolver_RNE rne(*m.chain, KDL::Vector::Zero());
  KDL::JntArray q(7), zero(7), ddq(7), tau(7);
  KDL::Wrenches w(m.chain->getNrOfSegments(), KDL::Wrench::Zero());
  std::mt19937 rng(3);
  double worst = 0.0;
  for (int trial = 0; trial < 100; ++trial) {
    const Vector7d qv = random_q(m, rng);
    update_franka_state(m, qv, Vector7d::Zero(), s);
    EXPECT_LT((s.M - s.M.transpose()).cwiseAbs().maxCoeff(), 1e-12);
    Eigen::SelfAdjointEigenSolver<Matrix7d> eig(s.M);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 1e-4);
    q.data = qv;
    for (int j = 0; j < 7; ++j) {
      KDL::SetToZero(ddq);
      ddq(j) = 1.0;
      ASSERT_GE(rne.CartToJnt(q, zero, ddq, w, tau), 0);
      worst = std::max(worst, (tau.data - s.M.col(j)).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(FrankaModel, RecursiveAlgorithmsMatchKdlSolvers) {
  // update_franka_state (own recursions) against update_franka_state_kdl (KDL's FK, Jacobian,
  // JacDot and ChainDynParam) at random states, with and without the tool.
  for (const double tool_mass : {0.0, 0.1}) {
    FrankaModelOptions o;
    o.tool_mass = tool_mass;
    o.tool_offset = Eigen::Vector3d(0.01, -0.02, 0.12);
    const FrankaModel m = make_franka_model(o);
    FrankaState a(m), b(m);
    std::mt19937 rng(11);
    double worst = 0.0;
    for (int trial = 0; trial < 200; ++trial) {
      const Vector7d q = random_q(m, rng), dq = random_dq(rng, 2.0);
      update_franka_state(m, q, dq, a);
      update_franka_state_kdl(m, q, dq, b);
      worst = std::max({worst, (a.tip_position - b.tip_position).cwiseAbs().maxCoeff(),
                        (a.tip_rotation - b.tip_rotation).cwiseAbs().maxCoeff(),
                        (a.J - b.J).cwiseAbs().maxCoeff(), (a.dJdq - b.dJdq).cwiseAbs().maxCoeff(),
                        (a.M - b.M).cwiseAbs().maxCoeff(), (a.Cdq - b.Cdq).cwiseAbs().maxCoeff(),
                        (a.g - b.g).cwiseAbs().maxCoeff()});
    }
    EXPECT_LT(worst, 1e-11) << "tool mass " << tool_mass;
  }
}

TEST(FrankaModel, ArticulatedBodyForwardDynamicsMatchesMassMatrixSolve) {
  // Oracle: M^-1 (tau - C dq - g) with M, C dq, g from KDL's ChainDynParam.
  const FrankaModel m = make_franka_model();
  FrankaState s(m), scratch(m);
  std::mt19937 rng(4);
  double worst = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const Vector7d q = random_q(m, rng), dq = random_dq(rng, 2.0), tau = random_dq(rng, 10.0);
    update_franka_state_kdl(m, q, dq, s);
    const Vector7d ref = s.M.llt().solve(tau - s.Cdq - s.g);
    const Vector7d aba = franka_forward_dynamics(m, q, dq, tau, scratch);
    worst = std::max(worst, (aba - ref).cwiseAbs().maxCoeff() / std::max(1.0, ref.cwiseAbs().maxCoeff()));
  }
  EXPECT_LT(worst, 1e-10);
}

TEST(FrankaModel, FrictionOpposesMotionAndVanishesAtRest) {
  const FrankaModel m = make_franka_model();
  EXPECT_LT(m.friction(Vector7d::Zero()).cwiseAbs().maxCoeff(), 1e-15);
  const Vector7d f = m.friction(Vector7d::Constant(0.5));
  for (int i = 0; i < 7; ++i) EXPECT_GT(f[i], 0.0);
  // Hand check, joint 1: phi1/(1+exp(-phi2 (0.5+phi3))) - phi1/(1+exp(-phi2 phi3)).
  const double e =
      0.54615 / (1 + std::exp(-5.1181 * (0.5 + 0.039533))) - 0.54615 / (1 + std::exp(-5.1181 * 0.039533));
  EXPECT_NEAR(f[0], e, 1e-15);
}

TEST(FrankaModel, RejectsBadOptions) {
  FrankaModelOptions o;
  o.tool_mass = -1.0;
  EXPECT_THROW(make_franka_model(o), std::invalid_argument);
  o.tool_mass = 0.1;
  o.tool_offset.x() = NAN;
  EXPECT_THROW(make_franka_model(o), std::invalid_argument);
}

}  // namespace
}  // namespace fg

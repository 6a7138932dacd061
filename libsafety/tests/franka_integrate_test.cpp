// The simulator's integrator: energy conservation of the unforced, undamped arm (tau = 0,
// gravity on, friction off), with the potential energy computed independently from the link
// centres of mass; and friction only ever removes energy.
#include "safety/franka_integrate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>

#include "safety/franka_model.hpp"
#include "safety/franka_state.hpp"

namespace fg {
namespace {

// T + V: T = dq^T M dq / 2 (KDL's M), V = -sum_i m_i g . c_i from forward kinematics of every
// segment's centre of mass (independent of KDL's dynamics).
struct Energy {
  explicit Energy(const FrankaModel& m) : model(m), fk(*m.chain), state(m) {}
  double kinetic(const Vector7d& q, const Vector7d& dq) {
    update_franka_state_kdl(model, q, dq, state);
    return 0.5 * dq.dot(state.M * dq);
  }
  double potential(const Vector7d& q) {
    KDL::JntArray qk(7);
    qk.data = q;
    double v = 0.0;
    for (unsigned i = 0; i < model.chain->getNrOfSegments(); ++i) {
      KDL::Frame f;
      fk.JntToCart(qk, f, static_cast<int>(i) + 1);
      const KDL::RigidBodyInertia& I = model.chain->getSegment(i).getInertia();
      const KDL::Vector c = f * I.getCOG();
      v -= I.getMass() * (model.options.gravity.x() * c.x() + model.options.gravity.y() * c.y() +
                          model.options.gravity.z() * c.z());
    }
    return v;
  }
  const FrankaModel& model;
  KDL::ChainFkSolverPos_recursive fk;
  FrankaState state;
};

// Runs `seconds` at 1 kHz under tau = 0 from (q0, 0); returns max |E - E0| / max T (the
// energy error relative to the energy exchanged between T and V).
double relative_drift(const FrankaModel& m, const Vector7d& q0, double seconds,
                      const FrankaIntegrateOptions& io, double* max_kinetic = nullptr) {
  FrankaState scratch(m);
  Energy e(m);
  Vector7d q = q0, dq = Vector7d::Zero();
  const double E0 = e.kinetic(q, dq) + e.potential(q);
  double worst = 0.0, tmax = 0.0;
  const int n = static_cast<int>(std::lround(seconds / 1e-3));
  for (int k = 0; k < n; ++k) {
    franka_integrate(m, scratch, q, dq, Vector7d::Zero(), 1e-3, io);
    const double T = e.kinetic(q, dq);
    tmax = std::max(tmax, T);
    worst = std::max(worst, std::abs(T + e.potential(q) - E0));
  }
  if (max_kinetic) *max_kinetic = tmax;
  return worst / tmax;
}

TEST(FrankaIntegrate, UnforcedUndampedArmConservesEnergy) {
  const FrankaModel m = make_franka_model();
  FrankaIntegrateOptions io;
  io.friction = false;
  double tmax = 0.0;
  const double drift = relative_drift(m, m.q_ready, 2.0, io, &tmax);
  std::printf("energy drift over 2 s at 1 kHz, RK4: %.3e of the peak kinetic energy %.3f J\n", drift, tmax);
  RecordProperty("relative_energy_drift", std::to_string(drift));
  EXPECT_GT(tmax, 1.0);  // the arm really falls and swings
  EXPECT_LT(drift, 1e-3);
  // A second start: a bent, twisted pose.
  Vector7d q1;
  q1 << 0.5, 0.3, -0.4, -1.5, 0.8, 2.0, -0.3;
  const double drift1 = relative_drift(m, q1, 2.0, io, &tmax);
  std::printf("second start: %.3e of %.3f J\n", drift1, tmax);
  EXPECT_LT(drift1, 1e-3);
}

TEST(FrankaIntegrate, SubstepsConvergeToTheSameTrajectory) {
  // RK4 is fourth order: 1 and 4 substeps agree closely over 0.5 s of free fall.
  const FrankaModel m = make_franka_model();
  FrankaState s(m);
  Vector7d qa = m.q_ready, va = Vector7d::Zero(), qb = qa, vb = va;
  FrankaIntegrateOptions one, four;
  four.substeps = 4;
  for (int k = 0; k < 500; ++k) {
    franka_integrate(m, s, qa, va, Vector7d::Zero(), 1e-3, one);
    franka_integrate(m, s, qb, vb, Vector7d::Zero(), 1e-3, four);
  }
  EXPECT_LT((qa - qb).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_GT((qa - m.q_ready).cwiseAbs().maxCoeff(), 0.1);  // it moved
}

TEST(FrankaIntegrate, FrictionDissipates) {
  const FrankaModel m = make_franka_model();
  FrankaState s(m);
  Energy e(m);
  Vector7d q = m.q_ready, dq = Vector7d::Constant(0.5);
  // dE/dt = -dq . tau_f(dq) <= 0 with friction; the frictionless run keeps E0.
  Vector7d q2 = q, dq2 = dq;
  FrankaIntegrateOptions with, without;
  without.friction = false;
  for (int k = 0; k < 300; ++k) {
    franka_integrate(m, s, q, dq, Vector7d::Zero(), 1e-3, with);
    franka_integrate(m, s, q2, dq2, Vector7d::Zero(), 1e-3, without);
  }
  EXPECT_LT(e.kinetic(q, dq) + e.potential(q), e.kinetic(q2, dq2) + e.potential(q2));
}

TEST(FrankaIntegrate, RejectsBadArguments) {
  const FrankaModel m = make_franka_model();
  FrankaState s(m);
  Vector7d q = m.q_ready, dq = Vector7d::Zero();
  EXPECT_THROW(franka_integrate(m, s, q, dq, Vector7d::Zero(), 0.0), std::invalid_argument);
  EXPECT_THROW(franka_integrate(m, s, q, dq, Vector7d::Zero(), NAN), std::invalid_argument);
  FrankaIntegrateOptions io;
  io.substeps = 0;
  EXPECT_THROW(franka_integrate(m, s, q, dq, Vector7d::Zero(), 1e-3, io), std::invalid_argument);
}

}  // namespace
}  // namespace fg

// joint_limit_rows.hpp: each of the 84 rows, evaluated at random decisions, equals the slack of
// its inequality written out directly (a . u - b = the limit minus the quantity), and the
// targets follow panda.md 3 and libfranka 0.8.0's reduced velocity limit.
#include "safety/joint_limit_rows.hpp"

#include <gtest/gtest.h>

#include <random>

namespace {

TEST(JointLimitRows, RowsAreTheirInequalities) {
  const fg::FrankaModel model = fg::make_franka_model();
  const fg::JointLimitOptions opt;
  const double dt = 1e-3;
  const fg::JointLimitTargets L = fg::joint_limit_targets(model, dt, opt);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int t = 0; t < 200; ++t) {
    fg::JointAffineModel m;
    for (int i = 0; i < 7; ++i) {
      m.q[i] = model.q_min[i] + (model.q_max[i] - model.q_min[i]) * (0.5 + 0.3 * N(rng));
      m.dq[i] = N(rng);
      m.ddq0[i] = 3 * N(rng);
      m.tau0[i] = 5 * N(rng);
    }
    m.Bq = fg::Matrix7d::Random();
    m.Bt = fg::Matrix7d::Random();
    fg::Vector7d tau_prev, ddq_prev, u;
    for (int i = 0; i < 7; ++i) {
      tau_prev[i] = 5 * N(rng);
      ddq_prev[i] = 3 * N(rng);
      u[i] = N(rng);
    }
    fg::ConstraintRows rows;
    fg::append_joint_limit_rows(model, m, tau_prev, ddq_prev, dt, opt, rows);
    ASSERT_EQ(rows.size(), 84u);
    const fg::Vector7d ddq = m.ddq0 + m.Bq * u, tau = m.tau0 + m.Bt * u;
    const double b1 = opt.position_alpha1, b2 = opt.position_alpha2;
    std::size_t r = 0;
    for (int i = 0; i < 7; ++i)
      for (int sgn : {1, -1}) {
        const double lim = sgn > 0 ? model.q_min[i] + opt.position_margin : model.q_max[i] - opt.position_margin;
        const double h = sgn * (m.q[i] - lim);
        const double want[6] = {
            sgn * ddq[i] + (b1 + b2) * sgn * m.dq[i] + b1 * b2 * h,          // psi2 of the position HOCBF
            -sgn * ddq[i] + opt.velocity_gain * (L.dq[i] - sgn * m.dq[i]),   // hd + gain h
            L.tau[i] - sgn * tau[i],
            L.dtau[i] - sgn * (tau[i] - tau_prev[i]),
            L.ddq[i] - sgn * ddq[i],
            L.jerk[i] * dt - sgn * (ddq[i] - ddq_prev[i])};
        for (double w : want) {
          EXPECT_NEAR(rows.a[r].dot(u) - rows.b[r], w, 1e-10 * (1 + std::abs(w))) << "row " << r;
          EXPECT_EQ(rows.index[r], i);
          ++r;
        }
      }
  }
}

TEST(JointLimitRows, TargetsAndOptions) {
  const fg::FrankaModel model = fg::make_franka_model();
  fg::JointLimitOptions opt;
  const fg::JointLimitTargets L = fg::joint_limit_targets(model, 1e-3, opt);
  EXPECT_NEAR(L.dq[0], (2.175 - 1e-3 - 3e-3 * 15.0) * 0.95, 1e-12);  // libfranka 0.8.0 rate_limiting.h rule
  EXPECT_NEAR(L.dtau[3], 1000.0 * 1e-3 * 0.8, 1e-12);
  EXPECT_NEAR(L.jerk[1], 3750.0 * 0.7, 1e-9);
  EXPECT_NEAR(L.tau[4], 12.0 * 0.95, 1e-12);
  opt.enabled = false;
  fg::ConstraintRows rows;
  fg::append_joint_limit_rows(model, fg::JointAffineModel{}, fg::Vector7d::Zero(), fg::Vector7d::Zero(), 1e-3, opt, rows);
  EXPECT_EQ(rows.size(), 0u);
  EXPECT_THROW(fg::append_joint_limit_rows(model, fg::JointAffineModel{}, fg::Vector7d::Zero(), fg::Vector7d::Zero(), 0.0,
                                           fg::JointLimitOptions{}, rows),
               std::invalid_argument);
  EXPECT_STREQ(fg::to_string(fg::RowKind::jerk), "jerk-max");
}

}  // namespace

// QP oracle tests: KKT conditions on every solve, a second solver (NLopt SLSQP) on thousands of
// seeded random feasible problems, Farkas certificates plus an NLopt COBYLA phase-1 LP on random
// infeasible ones.
#include "safety/qp.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <nlopt.hpp>
#include <random>

namespace {

struct Problem {
  Eigen::MatrixXd H, A;
  Eigen::VectorXd f, b;
};

// KKT residuals of (x, lambda): primal feasibility, dual feasibility, complementarity, stationarity.
void expect_kkt(const Problem& P, const fg::QpResult& r, double tol) {
  const Eigen::VectorXd s = P.A * r.x - P.b;
  const double scale = 1.0 + P.f.lpNorm<Eigen::Infinity>() + P.b.lpNorm<Eigen::Infinity>();
  for (int i = 0; i < s.size(); ++i) {
    EXPECT_GE(s[i], -tol * scale) << "primal row " << i;
    EXPECT_GE(r.lambda[i], 0.0) << "dual row " << i;
    EXPECT_LE(std::abs(r.lambda[i] * s[i]), tol * scale * (1.0 + r.lambda.lpNorm<Eigen::Infinity>()))
        << "complementarity row " << i;
  }
  const Eigen::VectorXd st = P.H * r.x + P.f - P.A.transpose() * r.lambda;
  EXPECT_LE(st.lpNorm<Eigen::Infinity>(), tol * scale * (1.0 + r.lambda.lpNorm<Eigen::Infinity>()))
      << "stationarity";
}

Problem random_feasible(std::mt19937_64& g, int n, int m) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Problem P;
  Eigen::MatrixXd Q(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) Q(i, j) = N(g);
  P.H = Q * Q.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
  P.f.resize(n);
  for (int i = 0; i < n; ++i) P.f[i] = 3.0 * N(g);
  Eigen::VectorXd x0(n);
  for (int i = 0; i < n; ++i) x0[i] = N(g);
  P.A.resize(m, n);
  P.b.resize(m);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j) P.A(i, j) = N(g);
    if (i > 0 && U(g) < 0.1) P.A.row(i) = P.A.row(i - 1) * (0.5 + U(g));  // parallel rows
    const double slack = U(g) < 0.3 ? 0.0 : U(g);                           // some exactly tight at x0
    P.b[i] = P.A.row(i).dot(x0) - slack;
  }
  return P;
}

struct SlsqpData {
  const Problem* P;
  int row;
};

double obj_fn(unsigned n, const double* x, double* grad, void* data) {
  const Problem& P = *static_cast<const Problem*>(data);
  Eigen::Map<const Eigen::VectorXd> X(x, n);
  const Eigen::VectorXd g = P.H * X + P.f;
  if (grad)
    for (unsigned i = 0; i < n; ++i) grad[i] = g[i];
  return 0.5 * X.dot(P.H * X) + P.f.dot(X);
}

// NLopt constraint form c(x) <= 0:  b_i - a_i x <= 0.
double con_fn(unsigned n, const double* x, double* grad, void* data) {
  const auto* d = static_cast<const SlsqpData*>(data);
  double v = d->P->b[d->row];
  for (unsigned j = 0; j < n; ++j) {
    v -= d->P->A(d->row, j) * x[j];
    if (grad) grad[j] = -d->P->A(d->row, j);
  }
  return v;
}

TEST(Qp, UnconstrainedAndSimpleBox) {
  Problem P;
  P.H = Eigen::MatrixXd::Identity(3, 3);
  P.f = Eigen::Vector3d(-1.0, 2.0, -3.0);
  // x_i >= -1, x_i <= 1
  P.A.resize(6, 3);
  P.A << Eigen::MatrixXd::Identity(3, 3), -Eigen::MatrixXd::Identity(3, 3);
  P.b = Eigen::VectorXd::Constant(6, -1.0);
  const auto r = fg::solve_qp(P.H, P.f, P.A, P.b);
  ASSERT_EQ(r.status, fg::QpStatus::optimal);
  // Projection of (1, -2, 3) onto the box: independent closed form.
  EXPECT_NEAR(r.x[0], 1.0, 1e-12);
  EXPECT_NEAR(r.x[1], -1.0, 1e-12);
  EXPECT_NEAR(r.x[2], 1.0, 1e-12);
  expect_kkt(P, r, 1e-10);
  fg::QpOptions o;
  o.identity_hessian = true;
  const auto ri = fg::solve_qp(Eigen::MatrixXd(), P.f, P.A, P.b, o);
  EXPECT_LE((ri.x - r.x).norm(), 1e-14);
}

TEST(Qp, RandomFeasibleAgainstSlsqp) {
  std::mt19937_64 g(12345);
  std::uniform_int_distribution<int> dn(1, 6), dm(0, 30);
  fg::QpWorkspace ws;
  fg::QpResult r;
  int compared = 0, agree = 0;
  const int count = 2000;
  for (int k = 0; k < count; ++k) {
    const int n = dn(g), m = dm(g);
    const Problem P = random_feasible(g, n, m);
    fg::solve_qp(P.H, P.f, P.A, P.b, ws, r);
    ASSERT_EQ(r.status, fg::QpStatus::optimal) << "problem " << k;
    expect_kkt(P, r, 1e-8);
    if (::testing::Test::HasFailure()) FAIL() << "KKT failed on problem " << k;

    nlopt::opt opt(nlopt::LD_SLSQP, n);
    opt.set_min_objective(obj_fn, const_cast<Problem*>(&P));
    std::vector<SlsqpData> cd(m);
    for (int i = 0; i < m; ++i) {
      cd[i] = {&P, i};
      opt.add_inequality_constraint(con_fn, &cd[i], 1e-12);
    }
    opt.set_xtol_rel(1e-14);
    opt.set_ftol_rel(1e-15);
    opt.set_maxeval(5000);
    std::vector<double> x(n, 0.0);
    double fs = 0.0;
    try {
      opt.optimize(x, fs);
    } catch (const std::exception&) {
      continue;  // SLSQP failure is not ours; counted below
    }
    Eigen::Map<Eigen::VectorXd> X(x.data(), n);
    const double viol = m > 0 ? (P.b - P.A * X).cwiseMax(0.0).maxCoeff() : 0.0;
    if (viol > 1e-7) continue;
    ++compared;
    // Ours is exact: no (nearly) feasible point may be better beyond the feasibility slack.
    const double scale = std::max(1.0, std::abs(r.objective));
    EXPECT_LE(r.objective, fs + 1e-6 * scale) << "problem " << k;
    if (std::abs(r.objective - fs) <= 1e-6 * scale) ++agree;
  }
  EXPECT_GE(compared, count * 95 / 100);
  EXPECT_GE(agree, compared * 99 / 100) << "agree " << agree << " of " << compared;
  std::printf("SLSQP compared %d of %d, objectives within 1e-6 relative: %d\n", compared, count, agree);
}

double phase1_obj(unsigned n, const double* x, double* grad, void*) {
  if (grad)
    for (unsigned i = 0; i < n; ++i) grad[i] = (i + 1 == n) ? 1.0 : 0.0;
  return x[n - 1];  // minimise the common slack t
}

TEST(Qp, RandomInfeasibleHaveCertificates) {
  std::mt19937_64 g(777);
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.1, 1.0);
  std::uniform_int_distribution<int> dn(1, 5), dm(2, 20);
  fg::QpWorkspace ws;
  fg::QpResult r;
  for (int k = 0; k < 1000; ++k) {
    const int n = dn(g), m = dm(g);
    Problem P = random_feasible(g, n, m);
    // Make it infeasible: row m-1 = -(sum y_i a_i)/y_m with b^T y = c > 0 (Farkas by construction).
    Eigen::VectorXd y(m);
    for (int i = 0; i < m; ++i) y[i] = U(g) < 0.5 ? 0.0 : U(g);
    y[m - 1] = U(g);
    Eigen::RowVectorXd s = Eigen::RowVectorXd::Zero(n);
    double sb = 0.0;
    for (int i = 0; i + 1 < m; ++i) {
      s += y[i] * P.A.row(i);
      sb += y[i] * P.b[i];
    }
    P.A.row(m - 1) = -s / y[m - 1];
    P.b[m - 1] = (U(g) - sb) / y[m - 1];
    fg::solve_qp(P.H, P.f, P.A, P.b, ws, r);
    ASSERT_EQ(r.status, fg::QpStatus::infeasible) << "problem " << k;
    // Our certificate: y >= 0, A^T y = 0, b^T y > 0.
    const double scale = 1.0 + P.A.lpNorm<Eigen::Infinity>();
    EXPECT_GE(r.farkas.minCoeff(), 0.0);
    EXPECT_LE((P.A.transpose() * r.farkas).lpNorm<Eigen::Infinity>(),
              1e-8 * scale * r.farkas.lpNorm<Eigen::Infinity>());
    EXPECT_GT(P.b.dot(r.farkas), 0.0) << "problem " << k;
    // Independent: phase-1 LP min t s.t. a_i x + t >= b_i (t >= -1) has t* > 0.
    if (k % 10 == 0) {
      nlopt::opt opt(nlopt::LN_COBYLA, n + 1);
      opt.set_min_objective(phase1_obj, nullptr);
      struct Row {
        const Problem* P;
        int i;
      };
      std::vector<Row> rows(m);
      for (int i = 0; i < m; ++i) {
        rows[i] = {&P, i};
        opt.add_inequality_constraint(
            [](unsigned nn, const double* x, double*, void* d) {
              const auto* rw = static_cast<const Row*>(d);
              double v = rw->P->b[rw->i] - x[nn - 1];
              for (unsigned j = 0; j + 1 < nn; ++j) v -= rw->P->A(rw->i, j) * x[j];
              return v;
            },
            &rows[i], 1e-12);
      }
      std::vector<double> lo(n + 1, -1e3), hi(n + 1, 1e3);
      lo[n] = -1.0;
      opt.set_lower_bounds(lo);
      opt.set_upper_bounds(hi);
      opt.set_xtol_rel(1e-12);
      opt.set_maxeval(20000);
      std::vector<double> x(n + 1, 0.0);
      x[n] = 1e2;
      double t = 0.0;
      try {
        opt.optimize(x, t);
      } catch (const std::exception&) {
      }
      // COBYLA may stop at a point violating its own constraints: use the true common slack.
      Eigen::Map<const Eigen::VectorXd> X(x.data(), n);
      const double t_eff = (P.b - P.A * X).maxCoeff();
      EXPECT_GT(t_eff, 1e-9) << "COBYLA found a feasible point for problem " << k;
    }
  }
}

TEST(Qp, ZeroRowWithPositiveBoundIsInfeasible) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(1, 2);
  Eigen::VectorXd b(1);
  b << 1.0;
  const auto r = fg::solve_qp(Eigen::MatrixXd::Identity(2, 2), Eigen::VectorXd::Zero(2), A, b);
  EXPECT_EQ(r.status, fg::QpStatus::infeasible);
  EXPECT_DOUBLE_EQ(r.farkas[0], 1.0);
}

TEST(Qp, RejectsBadShapesAndIndefiniteH) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(1, 2);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(1);
  EXPECT_THROW(fg::solve_qp(Eigen::MatrixXd::Identity(3, 3), Eigen::VectorXd::Zero(2), A, b),
               std::invalid_argument);
  Eigen::MatrixXd H = Eigen::MatrixXd::Identity(2, 2);
  H(1, 1) = -1.0;
  EXPECT_THROW(fg::solve_qp(H, Eigen::VectorXd::Zero(2), A, b), std::invalid_argument);
}

}  // namespace

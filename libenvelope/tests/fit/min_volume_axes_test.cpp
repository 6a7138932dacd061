#include "envelope/fit/min_volume_axes.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>
#include <nlopt.hpp>
#include <cstring>
#include <random>

#include "envelope/fit/kmeans.hpp"
#include "geometry/superellipsoid.hpp"

namespace {
using V = Eigen::Vector3d;

struct Case {
  std::vector<V> P;
  V c;
  Eigen::Matrix3d R;
  double n;
};

Case random_case(std::uint64_t seed) {
  std::mt19937_64 g(seed);
  auto u = [&] { return fg::uniform01(g()); };
  Case k;
  const V scale(0.05 * (0.2 + u()), 0.03 * (0.2 + u()), 0.005 * (0.2 + u()));
  const int m = 20 + static_cast<int>(u() * 200);
  k.R = Eigen::Quaterniond(u() - 0.5, u() - 0.5, u() - 0.5, u() - 0.5).normalized().toRotationMatrix();
  for (int i = 0; i < m; ++i)
    k.P.push_back(k.R * V((2 * u() - 1) * scale.x(), (2 * u() - 1) * scale.y(), (2 * u() - 1) * scale.z()) +
                  V(0.3, -0.1, 0.2));
  k.c = V(0.3, -0.1, 0.2) + 0.2 * k.R * scale.cwiseProduct(V(u() - 0.5, u() - 0.5, u() - 0.5));
  // Solve in a slightly different rotation than the data's (a general pose).
  k.R = k.R * Eigen::AngleAxisd(0.3 * (u() - 0.5), V(u(), u(), u()).normalized()).toRotationMatrix();
  k.n = 1.0 + 3.0 * u();
  return k;
}

fg::SuperEllipsoid shape(const Case& k, const V& s) {
  fg::SuperEllipsoid se;
  se.center = k.c, se.rotation = k.R, se.semi_axes = s, se.exponent = k.n;
  return se;
}

// Second solver: NLopt COBYLA on u directly (linear constraints W u <= 1, objective -sum log u).
double nlopt_log_volume(const Case& k, const fg::MinAxesResult& ref) {
  const double L = ref.scale, two_n = 2 * k.n;
  std::vector<V> W;
  for (const auto& p : k.P) {
    const V q = (k.R.transpose() * (p - k.c)).cwiseAbs() / L;
    // Diagonal scaling by our u only conditions the problem (x = u / u_ours); the optimum is NLopt's.
    W.push_back(V(std::pow(q[0], two_n), std::pow(q[1], two_n), std::pow(q[2], two_n)).cwiseProduct(ref.u));
  }
  nlopt::opt o(nlopt::LN_COBYLA, 3);
  auto f = [](const std::vector<double>& u, std::vector<double>& g, void*) {
    if (!g.empty()) g = {-1 / u[0], -1 / u[1], -1 / u[2]};
    return -(std::log(u[0]) + std::log(u[1]) + std::log(u[2]));
  };
  o.set_min_objective(f, nullptr);
  auto cf = [](const std::vector<double>& u, std::vector<double>& g, void* d) {
    const V& w = *static_cast<const V*>(d);
    if (!g.empty()) g = {w[0], w[1], w[2]};
    return w[0] * u[0] + w[1] * u[1] + w[2] * u[2] - 1;
  };
  for (auto& w : W) o.add_inequality_constraint(cf, &w, 0);
  o.set_lower_bounds({1e-12, 1e-12, 1e-12});
  o.set_initial_step(0.05);
  o.set_xtol_rel(1e-12);
  o.set_maxeval(20000);
  std::vector<double> u{0.5, 0.3, 0.6};  // feasible, away from the optimum
  double fv = 0;
  try {
    o.optimize(u, fv);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "nlopt: " << e.what();
  }
  double worst = 0;
  for (const auto& w : W) worst = std::max(worst, w.dot(V(u[0], u[1], u[2])));
  EXPECT_LE(worst, 1 + 1e-9);  // NLopt's answer is feasible (to its tolerance)
  V s;
  for (int j = 0; j < 3; ++j) s[j] = L * std::pow(u[j] * ref.u[j], -1 / two_n);
  return std::log(fg::superellipsoid_volume(s[0], s[1], s[2], k.n));
}

TEST(MinVolumeAxes, EnclosesAndIsTightOnEveryAxis) {
  for (std::uint64_t seed = 1; seed <= 300; ++seed) {
    const Case k = random_case(seed);
    const auto r = fg::min_volume_axes(k.P, k.c, k.R, k.n);
    ASSERT_EQ(r.status, fg::MinAxesResult::Status::optimal);
    const fg::SuperEllipsoid se = shape(k, r.semi_axes);
    double worst = 0;
    for (const auto& p : k.P) worst = std::max(worst, se.level(p));
    ASSERT_LE(worst, 1 - 1e-9) << seed;
    // Optimality: shrinking any one semi-axis by 1e-5 lets some point out.
    for (int j = 0; j < 3; ++j) {
      V s = r.semi_axes;
      s[j] *= 1 - 1e-5;
      const fg::SuperEllipsoid sh = shape(k, s);
      double w = 0;
      for (const auto& p : k.P) w = std::max(w, sh.level(p));
      EXPECT_GT(w, 1.0) << "seed " << seed << " axis " << j;
    }
  }
}

TEST(MinVolumeAxes, KktHoldsForTheBarrierMultipliers) {
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    const Case k = random_case(seed);
    const auto r = fg::min_volume_axes(k.P, k.c, k.R, k.n);
    const double L = r.scale, two_n = 2 * k.n;
    // Stationarity of max sum log u: 1/u_j = sum_i lambda_i W_ij with lambda >= 0.
    V sum = V::Zero();
    for (std::size_t a = 0; a < r.active.size(); ++a) {
      ASSERT_GE(r.multipliers[a], 0.0);
      const V q = (k.R.transpose() * (k.P[r.active[a]] - k.c)).cwiseAbs() / L;
      sum += r.multipliers[a] * V(std::pow(q[0], two_n), std::pow(q[1], two_n), std::pow(q[2], two_n));
    }
    // lambda_i = 1/(t s_i) with s_i ~ 1e-11 computed as 1 - W_i u: relative error ~1e-5 by cancellation.
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(sum[j] * r.u[j], 1.0, 2e-4) << seed;
  }
}

TEST(MinVolumeAxes, MatchesNloptCobyla) {
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    const Case k = random_case(seed);
    const auto r = fg::min_volume_axes(k.P, k.c, k.R, k.n);
    const double other = nlopt_log_volume(k, r);
    // Ours is at least as small (up to the 1e-9 margin), and NLopt agrees to 1e-6.
    EXPECT_LE(r.log_volume, other + 1e-6) << seed;
    EXPECT_NEAR(r.log_volume, other, 1e-6) << seed;
  }
}

// A start set (the previous solve's binding points, as the fit's searches pass it) changes only
// the work: the same optimum to the gap, even from a poor start (another case's indices), and
// with out-of-range indices ignored.
TEST(MinVolumeAxes, StartSetGivesTheSameOptimum) {
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const Case k = random_case(seed);
    const fg::MinAxesResult cold = fg::min_volume_axes(k.P, k.c, k.R, k.n);
    std::vector<int> active;
    for (std::size_t i = 0; i < cold.active.size(); ++i)
      if (cold.multipliers[i] > 1e-6) active.push_back(cold.active[i]);
    const std::vector<int> poor{0, 1, 2, 3, -4, static_cast<int>(k.P.size()) + 9};
    for (const std::vector<int>* start : {static_cast<const std::vector<int>*>(&active), &poor}) {
      fg::MinAxesOptions o;
      o.start = start;
      const fg::MinAxesResult warm = fg::min_volume_axes(k.P, k.c, k.R, k.n, o);
      ASSERT_EQ(warm.status, fg::MinAxesResult::Status::optimal);
      EXPECT_NEAR(warm.log_volume, cold.log_volume, 1e-8) << seed;
      double lv = 0.0;
      for (const auto& p : k.P) {
        const V q = (k.R.transpose() * (p - k.c)).cwiseAbs();
        double s = 0.0;
        for (int j = 0; j < 3; ++j) s += std::pow(q[j] / warm.semi_axes[j], 2.0 * k.n);
        lv = std::max(lv, s);
      }
      EXPECT_LE(lv, 1.0 - o.level_margin) << seed;
    }
  }
}

TEST(MinVolumeAxes, FlatSetUsesTheLowerBound) {
  std::vector<V> P{V(1, 0, 0), V(-1, 0, 0), V(0, 1, 0), V(0, -1, 0)};
  fg::MinAxesOptions o;
  o.min_semi_axis = 1e-3;
  const auto r = fg::min_volume_axes(P, V::Zero(), Eigen::Matrix3d::Identity(), 1.0, o);
  EXPECT_EQ(r.status, fg::MinAxesResult::Status::optimal);
  EXPECT_NEAR(r.semi_axes[2], 1e-3, 1e-9);
  EXPECT_THROW(fg::min_volume_axes({}, V::Zero(), Eigen::Matrix3d::Identity(), 1.0), std::invalid_argument);
}
}  // namespace

namespace {
// The exact active-set finish against the barrier alone (the independent path): the same optimum
// on random cases, every point enclosed, and far fewer Newton steps.
TEST(MinVolumeAxes, ExactFinishMatchesTheBarrier) {
  long steps_exact = 0, steps_barrier = 0;
  for (std::uint64_t seed = 1; seed <= 300; ++seed) {
    const Case k = random_case(seed);
    fg::MinAxesOptions ob, oe;
    ob.exact = false, oe.exact = true;
    const auto b = fg::min_volume_axes(k.P, k.c, k.R, k.n, ob);
    const auto e = fg::min_volume_axes(k.P, k.c, k.R, k.n, oe);
    ASSERT_EQ(e.status, fg::MinAxesResult::Status::optimal) << seed;
    // The barrier stops at a duality gap of 1e-10 (log-volume); the exact optimum is below it.
    EXPECT_LE(e.log_volume, b.log_volume + 1e-12) << seed;
    EXPECT_NEAR(e.log_volume, b.log_volume, 1e-9) << seed;
    const fg::SuperEllipsoid se = shape(k, e.semi_axes);
    double worst = 0;
    for (const auto& p : k.P) worst = std::max(worst, se.level(p));
    EXPECT_LE(worst, 1 - oe.level_margin) << seed;
    steps_exact += e.newton_steps, steps_barrier += b.newton_steps;
  }
  EXPECT_LT(2 * steps_exact, steps_barrier);
}
// The barrier's hand-written Cholesky solve has Eigen::LLT's bits: on Newton systems of every
// scale and conditioning (H = D + sum w a a^T as the barrier forms it), on matrices that are not
// positive definite (LLT stops at the pivot and solves with the factor as it stands) and with
// NaN and infinite entries. Only the lower triangle is read: the upper one is garbage here.
TEST(MinVolumeAxes, NewtonSolveHasTheBitsOfEigenLLT) {
  std::mt19937_64 g(7);
  auto u = [&] { return fg::uniform01(g()); };
  const auto same = [](double a, double b) {
    return (std::isnan(a) && std::isnan(b)) || std::memcmp(&a, &b, sizeof a) == 0;
  };
  int checked = 0, not_pd = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    Eigen::Matrix3d H;
    const int kind = trial % 5;
    if (kind <= 2) {  // the barrier's form, scales 10^-30 .. 10^30, rows nearly parallel for kind 2
      const double t = std::pow(10.0, 60.0 * u() - 30.0);
      H = (t * V(u() + 1e-3, u() + 1e-3, u() + 1e-3).cwiseInverse().cwiseAbs2()).asDiagonal();
      const V base(u(), u(), u());
      for (int i = 0, rows = 1 + static_cast<int>(u() * 12); i < rows; ++i) {
        const V a = kind == 2 ? V(base + 1e-9 * V(u(), u(), u())) : V(u(), u(), u());
        H += std::pow(10.0, 20.0 * u() - 10.0) * a * a.transpose();
      }
    } else {  // any symmetric matrix: many not positive definite; some NaN or infinite entries
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c <= r; ++c) H(r, c) = H(c, r) = (2.0 * u() - 1.0) * std::pow(10.0, 6.0 * u() - 3.0);
      if (kind == 4 && u() < 0.2) H(static_cast<int>(u() * 3), 0) = u() < 0.5 ? NAN : INFINITY;
    }
    const V rhs(2.0 * u() - 1.0, 2.0 * u() - 1.0, 2.0 * u() - 1.0);
    const Eigen::LLT<Eigen::Matrix3d> llt(H);  // reads the lower triangle
    const V want = -llt.solve(rhs);
    Eigen::Matrix3d junk = H;
    junk(0, 1) = junk(0, 2) = junk(1, 2) = 12345.678;  // not read
    const V got = fg::detail::newton_direction(junk, rhs);
    not_pd += llt.info() != Eigen::Success;
    for (int j = 0; j < 3; ++j) ASSERT_TRUE(same(got[j], want[j])) << trial << " " << j << " " << got[j] << " " << want[j];
    ++checked;
  }
  EXPECT_EQ(checked, 20000);
  EXPECT_GT(not_pd, 1000);  // the failing path really ran
}
}  // namespace

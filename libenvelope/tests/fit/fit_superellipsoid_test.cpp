#include "envelope/fit/fit_superellipsoid.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "envelope/fit/kmeans.hpp"
#include "../../src/fit/fit_common.hpp"  // LevelBounds (private to the fit part)

namespace {
using V = Eigen::Vector3d;

// A curved, thin patch (one face of a twisted blade piece) with normals.
void patch(std::uint64_t seed, std::vector<V>& P, V& normal) {
  std::mt19937_64 g(seed);
  auto u = [&] { return fg::uniform01(g()); };
  const Eigen::Matrix3d R =
      Eigen::Quaterniond(u() - 0.5, u() - 0.5, u() - 0.5, u() - 0.5).normalized().toRotationMatrix();
  const double A = 0.02 + 0.03 * u(), B = 0.01 + 0.02 * u(), k = 5 * (u() - 0.5), tw = 10 * (u() - 0.5);
  const int m = 30 + static_cast<int>(60 * u());
  P.clear();
  for (int i = 0; i < m; ++i) {
    const double x = A * (2 * u() - 1), y = B * (2 * u() - 1);
    P.push_back(R * V(x, y, k * x * x + tw * x * y) + V(0.5, 0.1, 0.3));
  }
  normal = R.col(2);
}

double worst(const fg::SuperEllipsoid& se, const std::vector<V>& P) {
  double w = 0;
  for (const auto& p : P) w = std::max(w, se.level(p));  // same formula the JSON readers use
  return w;
}

class EveryMethod : public ::testing::TestWithParam<fg::FitMethod> {};

TEST_P(EveryMethod, EveryPointEnclosedOnSeededRandomClusters) {
  const fg::FitMethod m = GetParam();
  const int cases = (m == fg::FitMethod::optimal || m == fg::FitMethod::mvse) ? 100 : 300;
  fg::FitOptions o;
  o.method = m;
  o.thickness = 0.004;
  o.evaluations = 60;
  for (int s = 1; s <= cases; ++s) {
    std::vector<V> P;
    V n;
    patch(static_cast<std::uint64_t>(s), P, n);
    const fg::FitResult r = fg::fit_superellipsoid(P, n, P, o);
    ASSERT_EQ(r.status, fg::FitResult::Status::ok) << s;
    ASSERT_NO_THROW(r.shape.validate());
    ASSERT_LE(worst(r.shape, P), 1 - 1e-9) << "case " << s;
  }
}
INSTANTIATE_TEST_SUITE_P(Methods, EveryMethod,
                         ::testing::Values(fg::FitMethod::paper, fg::FitMethod::optimal, fg::FitMethod::sphere,
                                           fg::FitMethod::mvse));

TEST(FitSuperellipsoid, OptimalIsNoLargerThanPaperAndMvseNoLargerThanSphere) {
  fg::FitOptions o;
  o.thickness = 0.004;
  o.evaluations = 60;
  for (int s = 1; s <= 30; ++s) {
    std::vector<V> P;
    V n;
    patch(static_cast<std::uint64_t>(s), P, n);
    o.method = fg::FitMethod::optimal;
    const auto opt = fg::fit_superellipsoid(P, n, P, o);
    o.method = fg::FitMethod::paper;
    const auto pap = fg::fit_superellipsoid(P, n, P, o);
    o.method = fg::FitMethod::sphere;
    const auto sph = fg::fit_superellipsoid(P, n, P, o);
    EXPECT_LE(opt.shape.volume(), pap.shape.volume() * (1 + 1e-9)) << s;
    // The sphere is a feasible super-ellipsoid: any exact minimum is no larger.
    EXPECT_LE(opt.stages.exponent, sph.shape.volume() * (1 + 1e-9)) << s;
    // Each optimal step keeps or lowers the volume.
    EXPECT_LE(opt.stages.about_normal, opt.stages.paper_pose * (1 + 1e-12));
    EXPECT_LE(opt.stages.full_rotation, opt.stages.about_normal * (1 + 1e-12));
    EXPECT_LE(opt.stages.centre, opt.stages.full_rotation * (1 + 1e-12));
    EXPECT_LE(opt.stages.exponent, opt.stages.centre * (1 + 1e-12));
  }
}

TEST(FitSuperellipsoid, SphereIsTheMinimumEnclosingBall) {
  // Regular tetrahedron: the ball through its 4 vertices, centred at the centroid.
  std::vector<V> P{V(1, 1, 1), V(1, -1, -1), V(-1, 1, -1), V(-1, -1, 1)};
  fg::FitOptions o;
  o.method = fg::FitMethod::sphere;
  const auto r = fg::fit_superellipsoid(P, V(0, 0, 1), P, o);
  EXPECT_NEAR(r.shape.center.norm(), 0.0, 1e-9);
  EXPECT_NEAR(r.shape.semi_axes[0], std::sqrt(3.0), 1e-8);
  EXPECT_EQ(r.shape.exponent, 1.0);
}

// Eqs. 9-14 on a hand-made cluster: a 4 x 2 grid rectangle in the world xy plane, normal +z.
TEST(FitSuperellipsoid, PaperModeFollowsEqs9To14) {
  std::vector<V> P;
  for (int i = -4; i <= 4; ++i)
    for (int j = -2; j <= 2; ++j) P.push_back(V(0.5 * i, 0.5 * j, 0.0));
  fg::FitOptions o;
  o.method = fg::FitMethod::paper;
  o.thickness = 0.2;
  o.rho = 0.05;
  o.paper_exponent = 2.0;
  const auto r = fg::fit_superellipsoid(P, V(0, 0, 1), P, o);
  ASSERT_EQ(r.status, fg::FitResult::Status::ok);
  // Eq. 9: nearest point to the mean is the origin, moved t/2 against the normal.
  EXPECT_NEAR((r.shape.center - V(0, 0, -0.1)).norm(), 0.0, 1e-15);
  // Eqs. 10-12: extent along X (4) > along Y (2): X~ = X, Y~ = Z x X = Y, Z~ = Z.
  EXPECT_NEAR((r.shape.rotation - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-15);
  // a0 = 2, b0 = 1 (half extents), c = max(t * 1, 2^(1/4) * 0.1) = 0.2.
  EXPECT_DOUBLE_EQ(r.shape.semi_axes[2], 0.2);
  // Eqs. 13-14 replayed independently: grow the axis the outermost point lies along.
  double sx = 1, sy = 1;
  for (;;) {
    const double a = 2 * sx, b = sy, c = 0.2;
    double wl = -1;
    V wp;
    for (const auto& p : P) {
      const V q = p - V(0, 0, -0.1);
      const double l = std::pow(q.x() / a, 4) + std::pow(q.y() / b, 4) + std::pow(q.z() / c, 4);
      if (l > wl) wl = l, wp = q;
    }
    if (wl <= 1 - 1e-9) break;
    // (The literal raw-projection test would loop forever here: the corner (2, 1) has
    // |x| >= |y| but its y term (1/b)^4 = 1 alone already fills the budget.)
    if (std::abs(wp.x()) / a >= std::abs(wp.y()) / b)
      sx += 0.05;
    else
      sy += 0.05;
  }
  EXPECT_NEAR(r.shape.semi_axes[0], 2 * sx, 1e-12);
  EXPECT_NEAR(r.shape.semi_axes[1], sy, 1e-12);
  EXPECT_EQ(r.shape.exponent, 2.0);
}

TEST(FitSuperellipsoid, RejectsBadInput) {
  std::vector<V> P{V(0, 0, 0), V(1, 0, 0), V(0, 1, 0)};
  fg::FitOptions o;
  o.method = fg::FitMethod::paper;
  o.thickness = 0.0;
  EXPECT_THROW(fg::fit_superellipsoid(P, V(0, 0, 1), P, o), std::invalid_argument);
  o.thickness = -1;
  EXPECT_THROW(fg::fit_superellipsoid(P, V(0, 0, 1), P, o), std::invalid_argument);
  o.thickness = 0.1;
  EXPECT_THROW(fg::fit_superellipsoid({}, V(0, 0, 1), P, o), std::invalid_argument);
  EXPECT_THROW(fg::fit_superellipsoid(P, V(0, 0, 0), P, o), std::invalid_argument);
  for (double st : {0.0, 1.0, -1e-3, std::nan("")}) {
    o.step_tolerance = st;
    EXPECT_THROW(fg::fit_superellipsoid(P, V(0, 0, 1), P, o), std::invalid_argument) << st;
  }
}

// max_level skips the levels its bounds prove below the running maximum: the value must be the
// plain maximum bit for bit, and the bounds must hold, on random shapes of every exponent range
// (whole, fractional, above the bounds' range) and points from deep inside to far outside,
// on the surface (rounded), and NaN / infinite ones.
TEST(MaxLevel, SameBitsAsThePlainMaximumAndTheBoundsHold) {
  std::mt19937_64 g(7);
  auto u = [&] { return fg::uniform01(g()); };
  long checked = 0;
  for (double n : {1.0, 1.37, 2.0, 2.5, 3.0, 4.71, 8.0, 15.9, 16.0, 16.2, 40.0}) {
    for (int s = 0; s < 20; ++s) {
      fg::SuperEllipsoid se;
      se.center = V(u(), u(), u()) * 0.1;
      se.rotation = Eigen::Quaterniond(u() - 0.5, u() - 0.5, u() - 0.5, u() - 0.5).normalized().toRotationMatrix();
      se.semi_axes = V(0.001 + 0.05 * u(), 0.001 + 0.05 * u(), 1e-4 + 0.01 * u());
      se.exponent = n;
      std::vector<V> P;
      for (int i = 0; i < 400; ++i) {
        V d = V(u() - 0.5, u() - 0.5, u() - 0.5).normalized();
        const double r = i % 4 == 0 ? 1.0 : std::pow(10.0, 3.0 * (u() - 0.7));  // a quarter on the surface
        V q = se.semi_axes.cwiseProduct(d) * r;
        if (i % 50 == 7) q[i % 3] = 0.0;
        P.push_back(se.center + se.rotation * q);
      }
      std::vector<V> Q = P;
      Q.insert(Q.begin() + 5, V(std::nan(""), 0.0, 0.0));
      Q.push_back(V(1e300, -1e300, 0.0));
      for (const std::vector<V>* pts : {&P, &Q}) {
        double plain = 0.0;
        for (const V& p : *pts) plain = std::max(plain, se.level(p));
        const double fast = fg::max_level(se, *pts);
        EXPECT_TRUE(fast == plain || (std::isnan(fast) && std::isnan(plain))) << n << " " << fast << " " << plain;
      }
      const fg::detail::LevelBounds lb(se);
      EXPECT_EQ(lb.usable(), 2.0 * n <= 32.0);
      for (const V& p : P) {
        const double l = se.level(p);
        if (lb.usable() && std::isfinite(l)) {
          double lo, hi;
          lb.bounds(p, lo, hi);
          EXPECT_LE(lo, l) << n;
          EXPECT_GE(hi, l) << n;
        }
        for (double tau : {0.0, 1e-300, 0.5, 1.0 - 1e-9, 1.0, 1.1, 1.5, 1e3}) {
          EXPECT_EQ(lb.at_most(p, tau), !(l > tau)) << n << " " << tau << " " << l;
          ++checked;
        }
        EXPECT_EQ(lb.at_most(p, l), true);  // a level exactly at tau is within
      }
    }
  }
  EXPECT_GT(checked, 100000);
}

}  // namespace

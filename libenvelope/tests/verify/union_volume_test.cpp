// Oracles: the closed-form volume for one super-ellipsoid (within 0.1%), Monte Carlo
// for overlapping ones, the plain sum for disjoint ones.
#include "envelope/verify/union_volume.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

namespace {

fg::SuperEllipsoid body(const Eigen::Vector3d& c, double n, double angle) {
  fg::SuperEllipsoid s;
  s.center = c;
  s.rotation = Eigen::AngleAxisd(angle, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  s.semi_axes = {0.04, 0.02, 0.006};
  s.exponent = n;
  return s;
}

TEST(UnionVolume, SingleMatchesClosedForm) {
  for (double n : {1.0, 2.0, 3.0, 5.0}) {
    const std::vector<fg::SuperEllipsoid> env{body({0.5, 0.1, 0.3}, n, 0.7)};
    const fg::UnionVolumeResult r = fg::union_volume(env);
    const double exact = env[0].volume();
    EXPECT_NEAR(r.volume / exact, 1.0, 1e-3) << "n " << n;
    EXPECT_LE(std::abs(r.volume - exact), r.error_bound) << "n " << n;
    EXPECT_GT(r.rays, 1000u);
  }
}

TEST(UnionVolume, OverlappingMatchesMonteCarlo) {
  const std::vector<fg::SuperEllipsoid> env{body({0, 0, 0}, 2.0, 0.3), body({0.03, 0.01, 0.0}, 1.0, 1.1),
                                            body({0.0, 0.02, 0.004}, 3.0, 2.0)};
  const fg::UnionVolumeResult r = fg::union_volume(env);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (const auto& s : env) {
    Eigen::Vector3d a, b;
    s.aabb(a, b);
    lo = lo.cwiseMin(a);
    hi = hi.cwiseMax(b);
  }
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const int N = 2000000;
  int in = 0;
  for (int i = 0; i < N; ++i) {
    const Eigen::Vector3d p = lo + (hi - lo).cwiseProduct(Eigen::Vector3d(U(rng), U(rng), U(rng)));
    for (const auto& s : env)
      if (s.sigma(p) <= 0) {
        ++in;
        break;
      }
  }
  const double box = (hi - lo).prod();
  const double frac = double(in) / N;
  const double mc = frac * box, mc_sigma = std::sqrt(frac * (1 - frac) / N) * box;
  EXPECT_NEAR(r.volume, mc, 4 * mc_sigma + r.error_bound);
  EXPECT_NEAR(r.volume / mc, 1.0, 5e-3);
  double total = 0;
  for (const auto& s : env) total += s.volume();
  EXPECT_LT(r.volume, total * 0.95);  // they do overlap
}

TEST(UnionVolume, DisjointIsSum) {
  const std::vector<fg::SuperEllipsoid> env{body({0, 0, 0}, 2.0, 0.3), body({0.2, 0.0, 0.0}, 1.0, 1.1)};
  const fg::UnionVolumeResult r = fg::union_volume(env, {512});
  EXPECT_NEAR(r.volume / (env[0].volume() + env[1].volume()), 1.0, 2e-3);
  EXPECT_THROW(fg::union_volume({}), std::invalid_argument);
}

}  // namespace

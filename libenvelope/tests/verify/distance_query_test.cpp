// Oracle: Monte Carlo on the surface. Every surface point x (radial projections of random
// directions) gives |x - p| >= the true distance, so the reported distance must not exceed the
// samples' minimum, and the samples' minimum approaches it (within their spacing).
#include "envelope/verify/distance_query.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "test_meshes.hpp"

namespace {

fg::SuperEllipsoid random_superellipsoid(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  fg::SuperEllipsoid s;
  s.center = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.1;
  s.rotation =
      Eigen::Quaterniond(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
  s.semi_axes = Eigen::Vector3d(0.3 + 0.1 * u(rng), 0.15 + 0.05 * u(rng), 0.05 + 0.02 * u(rng));
  s.exponent = 1.0 + 1.5 * (u(rng) + 1.0);
  return s;
}

std::vector<Eigen::Vector3d> surface_samples(const fg::SuperEllipsoid& s, std::mt19937_64& rng, int n) {
  std::normal_distribution<double> g;
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d = s.rotation * Eigen::Vector3d(g(rng), g(rng), g(rng));
    const Eigen::Vector3d y = s.center + d;
    out.push_back(s.center + d / std::pow(s.level(y), 1.0 / (2.0 * s.exponent)));
  }
  return out;
}

TEST(DistanceQuery, PointAgainstMonteCarlo) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int c = 0; c < 25; ++c) {
    const fg::SuperEllipsoid s = random_superellipsoid(rng);
    Eigen::Vector3d p(u(rng), u(rng), u(rng));
    if (s.sigma(p) <= 0) continue;
    const fg::SuperellipsoidDistance d = fg::superellipsoid_distance(s, p, p);
    ASSERT_FALSE(d.inside);
    EXPECT_TRUE(d.converged);
    EXPECT_LE(d.lower_bound, d.distance);
    EXPECT_LE(d.distance - d.lower_bound, 1e-9);
    EXPECT_LE(std::abs(s.sigma(d.on_envelope)), 1e-6);
    double mc = INFINITY;
    for (const auto& x : surface_samples(s, rng, 100000)) mc = std::min(mc, (x - p).norm());
    EXPECT_LE(d.lower_bound, mc + 1e-12);
    EXPECT_LE(d.distance, mc + 1e-9);
    EXPECT_GE(d.distance, mc - 2e-3);  // the samples' spacing on a 0.6 m body
  }
}

TEST(DistanceQuery, SegmentAgainstMonteCarlo) {
  std::mt19937_64 rng(22);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int c = 0; c < 20; ++c) {
    const fg::SuperEllipsoid s = random_superellipsoid(rng);
    const Eigen::Vector3d p0(u(rng), u(rng), 0.6 + 0.2 * u(rng)), p1(u(rng), u(rng), 0.6 + 0.2 * u(rng));
    const fg::SuperellipsoidDistance d = fg::superellipsoid_distance(s, p0, p1);
    ASSERT_FALSE(d.inside);
    EXPECT_LE(d.lower_bound, d.distance);
    EXPECT_LE(d.distance - d.lower_bound, 1e-9);
    const std::vector<Eigen::Vector3d> xs = surface_samples(s, rng, 20000);
    double mc = INFINITY;
    for (int k = 0; k <= 400; ++k) {
      const Eigen::Vector3d y = p0 + (k / 400.0) * (p1 - p0);
      for (const auto& x : xs) mc = std::min(mc, (x - y).norm());
    }
    EXPECT_LE(d.lower_bound, mc + 1e-12);
    EXPECT_GE(d.distance, mc - 1e-2);
  }
}

TEST(DistanceQuery, InsideAndCrossing) {
  fg::SuperEllipsoid s;
  s.semi_axes = {0.1, 0.1, 0.1};
  EXPECT_TRUE(fg::superellipsoid_distance(s, {0, 0, 0.05}, {0, 0, 0.05}).inside);
  const fg::SuperellipsoidDistance x = fg::superellipsoid_distance(s, {-1, 0, 0}, {1, 0, 0});  // through it
  EXPECT_TRUE(x.inside);
  EXPECT_EQ(x.distance, 0.0);
  // A sphere: closed form |p| - r.
  const fg::SuperellipsoidDistance d = fg::superellipsoid_distance(s, {0.3, 0.4, 0}, {0.3, 0.4, 0});
  EXPECT_NEAR(d.distance, 0.4, 1e-9);
  EXPECT_LE(d.lower_bound, 0.4);
}

TEST(DistanceQuery, MeshAndEnvelopeTogether) {
  const fg::TriangleMesh m = fgtest::box({-0.1, -0.1, -0.1}, {0.1, 0.1, 0.1}, 2);
  fg::SuperEllipsoid s;
  s.semi_axes = {0.2, 0.2, 0.2};
  const fg::DistanceQueryResult r = fg::query_distances(m, {s}, {0.5, 0, 0}, {0.5, 0, 0});
  EXPECT_NEAR(r.mesh.distance, 0.4, 1e-15);
  EXPECT_NEAR(r.superellipsoids[0].distance, 0.3, 1e-9);
  EXPECT_EQ(r.mesh_blade, 0u);
  EXPECT_THROW(fg::query_distances(m, {}, {0, 0, 0}, {0, 0, 0}), std::invalid_argument);
}

}  // namespace

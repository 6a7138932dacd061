// segment_sigma.hpp against a brute-force scan of the segment, and the lower bound against
// sampled sigma, on random super-ellipsoids and segments.
#include "safety/segment_sigma.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

namespace {

fg::SuperEllipsoid random_se(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  fg::SuperEllipsoid se;
  se.center = Eigen::Vector3d(U(rng), U(rng), U(rng)) * 0.1;
  se.rotation = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
  se.semi_axes = Eigen::Vector3d(0.01 + 0.05 * U(rng), 0.01 + 0.05 * U(rng), 0.002 + 0.01 * U(rng));
  se.exponent = 1.0 + 3.0 * U(rng);
  return se;
}

TEST(SegmentSigma, MinimumMatchesBruteForce) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> N(0.0, 0.08);
  double worst = 0.0;
  for (int t = 0; t < 500; ++t) {
    const fg::SuperEllipsoid se = random_se(rng);
    const Eigen::Vector3d a = se.center + Eigen::Vector3d(N(rng), N(rng), N(rng));
    const Eigen::Vector3d b = se.center + Eigen::Vector3d(N(rng), N(rng), N(rng));
    const fg::SegmentSigma r = fg::segment_min_sigma(se, a, b);
    double brute = 1e300;
    for (int i = 0; i <= 20000; ++i) brute = std::min(brute, se.sigma(a + (b - a) * (i / 20000.0)));
    EXPECT_LE(r.sigma, brute + 1e-9 * (1.0 + std::abs(brute))) << t;  // never above the scan
    EXPECT_NEAR(r.sigma, se.sigma(r.p), 1e-12 * (1.0 + std::abs(r.sigma)));
    EXPECT_GE(r.s, 0.0);
    EXPECT_LE(r.s, 1.0);
    worst = std::max(worst, (brute - r.sigma) / (1.0 + std::abs(brute)));
    // The bound holds at every scanned point.
    const double lb = fg::segment_sigma_lower_bound(se, a, b);
    EXPECT_LE(lb, brute + 1e-12 * (1.0 + std::abs(brute))) << t;
  }
  std::printf("segment min: brute force above the bisection by at most %.2e (relative)\n", worst);
}

TEST(SegmentSigma, DegenerateAndEndpointCases) {
  fg::SuperEllipsoid se;
  se.semi_axes = Eigen::Vector3d(0.1, 0.1, 0.1);
  se.exponent = 2.0;
  const Eigen::Vector3d a(0.5, 0, 0);
  EXPECT_DOUBLE_EQ(fg::segment_min_sigma(se, a, a).s, 0.0);                        // a point
  EXPECT_NEAR(fg::segment_min_sigma(se, a, Eigen::Vector3d(1, 0, 0)).s, 0.0, 0);   // moving away
  EXPECT_NEAR(fg::segment_min_sigma(se, Eigen::Vector3d(1, 0, 0), a).s, 1.0, 0);   // moving closer
  const fg::SegmentSigma mid = fg::segment_min_sigma(se, Eigen::Vector3d(-1, 0.2, 0), Eigen::Vector3d(1, 0.2, 0));
  EXPECT_NEAR(mid.s, 0.5, 1e-8);
  EXPECT_NEAR(fg::point_segment_distance(Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(1, 0, 0)), 1.0, 1e-15);
}

}  // namespace

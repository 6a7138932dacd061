// segment_sigma.hpp against a brute-force scan of the segment, and the lower bound against
// sampled sigma, on random super-ellipsoids and segments.
#include "safety/segment_sigma.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <algorithm>
#include <random>
#include <vector>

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

// c plus a normal offset per coordinate, drawn x, y, z in order.
Eigen::Vector3d around(const Eigen::Vector3d& c, std::normal_distribution<double>& N, std::mt19937_64& rng) {
  const double x = N(rng), y = N(rng), z = N(rng);
  return c + Eigen::Vector3d(x, y, z);
}

TEST(SegmentSigma, MinimumMatchesBruteForce) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> N(0.0, 0.08);
  double worst = 0.0;
  for (int t = 0; t < 500; ++t) {
    const fg::SuperEllipsoid se = random_se(rng);
    const Eigen::Vector3d a = around(se.center, N, rng), b = around(se.center, N, rng);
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
    // Any hint (both ends, the answer itself, a nearby and a random point) gives the same
    // minimiser to the tolerance, and never a larger sigma than the scan.
    for (const double hint : {0.0, 1.0, r.s, std::clamp(r.s + 0.01, 0.0, 1.0), std::uniform_real_distribution<double>(0, 1)(rng)}) {
      const fg::SegmentSigma h = fg::segment_min_sigma(se, a, b, 1e-10, hint);
      EXPECT_NEAR(h.s, r.s, 2e-10) << t << " hint " << hint;
      EXPECT_LE(h.sigma, brute + 1e-9 * (1.0 + std::abs(brute))) << t << " hint " << hint;
    }
  }
  std::printf("segment min: brute force above the bisection by at most %.2e (relative)\n", worst);
}

// segment_enters agrees with the sign of the minimum (brute force over 20001 points, and the
// minimiser), away from ties within 1e-9 of the surface; half the cases enter.
TEST(SegmentSigma, EntersAgreesWithTheMinimum) {
  std::mt19937_64 rng(13);
  std::normal_distribution<double> N(0.0, 0.05);
  int entering = 0, compared = 0;
  for (int t = 0; t < 2000; ++t) {
    const fg::SuperEllipsoid se = random_se(rng);
    const Eigen::Vector3d a = around(se.center, N, rng), b = around(se.center, N, rng);
    double brute = 1e300;
    for (int i = 0; i <= 20000; ++i) brute = std::min(brute, se.sigma(a + (b - a) * (i / 20000.0)));
    const double m = std::min(brute, fg::segment_min_sigma(se, a, b).sigma);
    if (std::abs(m) < 1e-9) continue;
    ++compared;
    entering += m < 0.0;
    EXPECT_EQ(fg::segment_enters(se, a, b), m < 0.0) << t << " min " << m;
  }
  EXPECT_GT(entering, compared / 5);
  EXPECT_LT(entering, compared * 4 / 5);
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

// segment_distance_lower_bound never above the distance to points on the surface (support
// points in 4000 directions, against 201 points of the segment), and the culling threshold of
// scaled_segment_distance2 agrees in sign with segment_sigma_lower_bound.
TEST(SegmentSigma, DistanceBoundBelowSampledDistance) {
  std::mt19937_64 rng(12);
  std::normal_distribution<double> N(0.0, 0.1);
  int positive = 0;
  for (int t = 0; t < 200; ++t) {
    const fg::SuperEllipsoid se = random_se(rng);
    const Eigen::Vector3d a = around(se.center, N, rng), b = around(se.center, N, rng);
    std::vector<Eigen::Vector3d> surf;
    for (int k = 0; k < 4000; ++k) surf.push_back(se.support_point(Eigen::Vector3d(N(rng), N(rng), N(rng))));
    double sampled = 1e300;
    for (int i = 0; i <= 200; ++i) {
      const Eigen::Vector3d p = a + (b - a) * (i / 200.0);
      for (const auto& q : surf) sampled = std::min(sampled, (p - q).norm());
      if (se.sigma(p) <= 0.0) sampled = 0.0;
    }
    const double lb = fg::segment_distance_lower_bound(se, a, b);
    EXPECT_LE(lb, sampled) << t;
    if (lb > 0.0) ++positive;
    // The gauge bound alone (the rows' first, cheaper test) is never above the full bound.
    const double gf = fg::segment_gauge_factor(se.exponent);
    EXPECT_LE(fg::gauge_distance_lower_bound(fg::scaled_segment_distance(se, a, b), gf, se.semi_axes.minCoeff()), lb)
        << t;
    const double d2 = fg::scaled_segment_distance2(se, a, b);
    const double thr = fg::scaled_segment_outside_threshold(se.exponent);
    if (d2 > thr) {
      EXPECT_GT(fg::segment_sigma_lower_bound(se, a, b), -1e-9) << t;
      EXPECT_GT(sampled, 0.0) << t;  // and no sampled point of the segment is inside
    }
  }
  EXPECT_GT(positive, 50);  // the bound is not vacuous
}

// The gauge bound is what makes thin sets cullable: 5 cm off a 2 mm plate's face the bound
// from the centre distance alone is negative.
TEST(SegmentSigma, ThinPlateBoundIsTight) {
  fg::SuperEllipsoid se;
  se.semi_axes = Eigen::Vector3d(0.05, 0.07, 0.002);
  se.exponent = 4.0;
  const Eigen::Vector3d a(-0.02, 0.0, 0.052), b(0.02, 0.0, 0.052);
  const double lb = fg::segment_distance_lower_bound(se, a, b);
  EXPECT_GT(lb, 0.03);
  EXPECT_LE(lb, 0.05);
  EXPECT_GT(fg::segment_sigma_lower_bound(se, a, b), 1e6);
}

}  // namespace

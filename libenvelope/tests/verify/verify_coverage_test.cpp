// Oracles: a box inside a sphere (fully covered, certified), a box poking out of a sphere
// (covered area from an independent fine grid over each face, worst outside distance
// |corner| - r in closed form), seed independence of the verdict, determinism.
#include "envelope/verify/verify_coverage.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "test_meshes.hpp"

namespace {

fg::SuperEllipsoid sphere(double r) {
  fg::SuperEllipsoid s;
  s.semi_axes = Eigen::Vector3d::Constant(r);
  return s;
}

TEST(VerifyCoverage, BoxInsideSphereIsCertified) {
  const fg::TriangleMesh m = fgtest::box({-1, -1, -1}, {1, 1, 1}, 3);
  const auto r = fg::verify_coverage(m, {sphere(1.8)});
  EXPECT_TRUE(r.complete);
  EXPECT_EQ(r.covered_fraction, 1.0);
  EXPECT_NEAR(r.certified_fraction, 1.0, 1e-12);
  EXPECT_EQ(r.certified_triangles, m.triangles.size());
  EXPECT_NEAR(r.total_area, 24.0, 1e-12);
}

TEST(VerifyCoverage, BoxPokingOutOfSphere) {
  const double R = 1.5;
  const fg::TriangleMesh m = fgtest::box({-1, -1, -1}, {1, 1, 1}, 2);
  const auto r = fg::verify_coverage(m, {sphere(R)});
  EXPECT_FALSE(r.complete);
  // Independent: fraction of a face z = 1 with x^2 + y^2 <= R^2 - 1 on a fine grid.
  const int G = 2000;
  long in = 0;
  for (int i = 0; i < G; ++i)
    for (int j = 0; j < G; ++j) {
      const double x = -1 + (i + 0.5) * 2.0 / G, y = -1 + (j + 0.5) * 2.0 / G;
      if (x * x + y * y + 1 <= R * R) ++in;
    }
  EXPECT_NEAR(r.covered_fraction, double(in) / G / G, 2e-3);
  // Worst outside: towards the corners, |p| - R along the sphere's normal.
  EXPECT_LE(r.worst_outside, std::sqrt(3.0) - R + 1e-12);
  EXPECT_GT(r.worst_outside, 0.9 * (std::sqrt(3.0) - R));
  EXPECT_NEAR(r.worst_outside, r.worst_point.norm() - R, 1e-12);
  EXPECT_EQ(r.worst_superellipsoid, 0);
  // Triangles touching a cube corner poke out; the others (face centre and two edge
  // midpoints, all within sqrt(2) < R) are certified. The corner patches join through shared
  // edge-midpoint vertices into one region around the whole box.
  EXPECT_EQ(r.uncovered_triangles + r.certified_triangles, m.triangles.size());
  EXPECT_GT(r.certified_triangles, 0u);
  ASSERT_EQ(r.regions.size(), 1u);
  EXPECT_EQ(r.regions[0].triangle_count, r.uncovered_triangles);
}

TEST(VerifyCoverage, MissingPieceReportedAndDeterministic) {
  // Two spheres cover the left and right halves of a long box; removing one leaves a region.
  const fg::TriangleMesh m = fgtest::box({-2, -0.2, -0.2}, {2, 0.2, 0.2}, 8);
  fg::SuperEllipsoid a = sphere(1.4), b = sphere(1.4);
  a.center = {-1, 0, 0};
  b.center = {1, 0, 0};
  EXPECT_TRUE(fg::verify_coverage(m, {a, b}).complete);
  const auto r1 = fg::verify_coverage(m, {a});
  const auto r2 = fg::verify_coverage(m, {a});
  EXPECT_FALSE(r1.complete);
  EXPECT_GT(r1.worst_point.x(), 0.3);
  ASSERT_FALSE(r1.regions.empty());
  EXPECT_GT(r1.regions[0].centroid.x(), 0.5);
  EXPECT_NEAR(r1.covered_fraction, 0.5, 0.1);
  EXPECT_EQ(r1.covered_fraction, r2.covered_fraction);
  EXPECT_EQ(r1.worst_outside, r2.worst_outside);
  fg::CoverageOptions o;
  o.seed = 99;
  const auto r3 = fg::verify_coverage(m, {a}, o);
  EXPECT_NE(r1.covered_fraction, r3.covered_fraction);
  EXPECT_NEAR(r1.covered_fraction, r3.covered_fraction, 1e-2);
}

TEST(VerifyCoverage, EdgeGapFoundWhereSamplesMiss) {
  // A thin triangle; spheres at its two base vertices (radius 0.999) and one above the base
  // midpoint (radius 0.4999) cover it except a sliver on the base around x = 0 (area ~1e-7):
  // the edge trace must find it although the coarse samples cannot.
  fg::TriangleMesh m;
  m.vertices = {{-1, 0, 0}, {1, 0, 0}, {0, 0.05, 0}};
  m.triangles = {{0, 1, 2}};
  fg::SuperEllipsoid a = sphere(0.999), b = sphere(0.999), c = sphere(0.4999);
  a.center = {-1, 0, 0};
  b.center = {1, 0, 0};
  c.center = {0, 0.5, 0};
  fg::CoverageOptions o;
  o.min_subdivisions = o.max_subdivisions = 2;
  const auto r = fg::verify_coverage(m, {a, b, c}, o);
  EXPECT_FALSE(r.complete);
  EXPECT_EQ(r.edge_gaps, 1u);
  EXPECT_EQ(r.samples_outside, 0u);
  // The gap's midpoint (0, 0, 0): 1e-4 outside the upper sphere, 1e-3 outside the others.
  EXPECT_NEAR(r.worst_outside, 1e-4, 1e-12);
  EXPECT_EQ(r.worst_superellipsoid, 2);
  EXPECT_NEAR(r.worst_point.norm(), 0.0, 1e-12);
}

}  // namespace

// The input-precision tolerance: a box whose corners poke 1e-8 m out of a sphere is covered
// within 2e-8 m, not within 2e-9 m nor exactly (no point of the box is farther out than the
// corners' |corner| - r = 1e-8 m: the oracle).
TEST(VerifyCoverage, ToleranceCoversOnlyWhatIsWithinIt) {
  const fg::TriangleMesh m = fgtest::box({-1, -1, -1}, {1, 1, 1}, 1);
  const double poke = 1e-8;
  const std::vector<fg::SuperEllipsoid> env = {sphere(std::sqrt(3.0) - poke)};
  fg::CoverageOptions opt;
  const auto exact = fg::verify_coverage(m, env, opt);
  EXPECT_FALSE(exact.complete);
  EXPECT_EQ(exact.within_tolerance, 0u);
  EXPECT_GT(exact.worst_outside, 0.0);
  EXPECT_LE(exact.worst_outside, poke * (1 + 1e-6));
  opt.tolerance = 2e-9;
  EXPECT_FALSE(fg::verify_coverage(m, env, opt).complete);
  opt.tolerance = 2 * poke;
  const auto tolerant = fg::verify_coverage(m, env, opt);
  EXPECT_TRUE(tolerant.complete);
  EXPECT_GT(tolerant.within_tolerance, 0u);
  EXPECT_EQ(tolerant.tolerance, 2 * poke);
  EXPECT_EQ(tolerant.covered_fraction, 1.0);
  opt.tolerance = -1.0;
  EXPECT_THROW(fg::verify_coverage(m, env, opt), std::invalid_argument);
}

// Oracle: two box blades facing each other across a gap, each in a sphere; every ray from a
// facing face is straight across, so true gap = 2 and the free gap is closed form per ray
// (2 - the two chords leaving the spheres), evaluated here for the same triangle centroids.
#include "envelope/verify/free_space.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "test_meshes.hpp"

namespace {

TEST(FreeSpace, TwoBoxBladesClosedForm) {
  fg::TriangleMesh m;
  fgtest::append_box(m, {-0.5, -0.5, -0.5}, {0.5, 0.5, 0.5}, 4);
  fgtest::append_box(m, {2.5, -0.5, -0.5}, {3.5, 0.5, 0.5}, 4);
  fg::SuperEllipsoid a, b;
  a.semi_axes = b.semi_axes = Eigen::Vector3d::Constant(0.9);
  b.center = {3, 0, 0};
  const auto r = fg::measure_free_space(m, {b, a});  // order: assignment is by content
  EXPECT_EQ(r.blades, 2u);
  ASSERT_EQ(r.superellipsoid_blade.size(), 2u);
  EXPECT_EQ(r.superellipsoid_blade[0], 1u);
  EXPECT_EQ(r.superellipsoid_blade[1], 0u);
  ASSERT_EQ(r.passages.size(), 1u);
  const auto& p = r.passages[0];
  // Expected: centroids of the triangles on A's +x face and B's -x face (same by symmetry).
  std::vector<double> expect;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d c = (m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]) / 3.0;
    if (std::abs(c.x() - 0.5) > 1e-12 && std::abs(c.x() - 2.5) > 1e-12) continue;
    const double chord = std::sqrt(0.81 - c.y() * c.y() - c.z() * c.z()) - 0.5;
    expect.push_back(2.0 - 2.0 * chord);
  }
  std::sort(expect.begin(), expect.end());
  EXPECT_EQ(p.rays, expect.size());
  EXPECT_NEAR(p.true_min, 2.0, 1e-12);
  EXPECT_NEAR(p.true_median, 2.0, 1e-12);
  EXPECT_NEAR(p.free_min, expect.front(), 1e-12);
  EXPECT_NEAR(p.free_median, 0.5 * (expect[expect.size() / 2 - 1] + expect[expect.size() / 2]), 1e-12);
  EXPECT_NEAR(p.ratio_min, expect.front() / 2.0, 1e-12);
  ASSERT_TRUE(r.has_clearance);
  EXPECT_NEAR(r.min_clearance, 3.0 - 1.8, 1e-9);
  ASSERT_EQ(r.clearances.size(), 1u);
  EXPECT_FALSE(r.clearances[0].intersecting);
}

TEST(FreeSpace, SingleBladeHasNoPassage) {
  const fg::TriangleMesh m = fgtest::box({-0.5, -0.5, -0.5}, {0.5, 0.5, 0.5}, 2);
  fg::SuperEllipsoid a;
  const auto r = fg::measure_free_space(m, {a});
  EXPECT_EQ(r.blades, 1u);
  EXPECT_TRUE(r.passages.empty());
  EXPECT_FALSE(r.has_clearance);
}

}  // namespace

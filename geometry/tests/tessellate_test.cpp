#include "geometry/tessellate.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <map>
#include <utility>

namespace {

fg::SuperEllipsoid body(double n) {
  fg::SuperEllipsoid s;
  s.center = {0.1, -0.2, 0.3};
  s.rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  s.semi_axes = {0.05, 0.02, 0.004};
  s.exponent = n;
  return s;
}

// Volume by the divergence theorem, computed here (not through mesh.cpp).
double volume(const fg::TriangleMesh& m) {
  double v = 0;
  for (const auto& t : m.triangles)
    v += m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]])) / 6.0;
  return v;
}

TEST(Tessellate, CountsWatertightOrientedOnSurface) {
  for (double n : {1.0, 2.0, 4.0}) {
    for (int level = 0; level <= 4; ++level) {
      const fg::SuperEllipsoid s = body(n);
      const fg::TriangleMesh m = fg::tessellate(s, level);
      const std::size_t f = 20u << (2 * level);
      ASSERT_EQ(m.triangles.size(), f);
      ASSERT_EQ(m.vertices.size(), f / 2 + 2);
      for (const auto& p : m.vertices) EXPECT_NEAR(s.sigma(p), 0.0, 1e-12);
      // Every directed edge appears once and its reverse once: closed and consistently oriented.
      std::map<std::pair<int, int>, int> directed;
      for (const auto& t : m.triangles)
        for (int e = 0; e < 3; ++e) ++directed[{t[e], t[(e + 1) % 3]}];
      for (const auto& [e, c] : directed) {
        EXPECT_EQ(c, 1);
        EXPECT_EQ(directed.count({e.second, e.first}), 1u);
      }
      EXPECT_GT(volume(m), 0.0);  // outward
      EXPECT_LT(volume(m), s.volume() * (1 + 1e-12));  // inscribed
    }
  }
}

TEST(Tessellate, VolumeConvergesToClosedForm) {
  for (double n : {1.0, 2.0}) {
    const fg::SuperEllipsoid s = body(n);
    const double v6 = volume(fg::tessellate(s, 6));
    EXPECT_NEAR(v6 / s.volume(), 1.0, 2e-3) << n;
    EXPECT_GT(v6, volume(fg::tessellate(s, 5)));
  }
}

TEST(Tessellate, ManyBodiesAndBadLevel) {
  const fg::TriangleMesh m = fg::tessellate(std::vector<fg::SuperEllipsoid>{body(1), body(2)}, 2);
  EXPECT_EQ(m.triangles.size(), 2u * 320u);
  EXPECT_THROW(fg::tessellate(body(1), 9), std::invalid_argument);
  EXPECT_THROW(fg::tessellate(body(1), -1), std::invalid_argument);
}

TEST(SurfaceGrid, OnTheSurfaceWithPolesAndAxisEnds) {
  for (double n : {1.0, 2.0, 5.0}) {
    const fg::SuperEllipsoid s = body(n);
    const std::vector<Eigen::Vector3d> g = fg::surface_grid(s, 7, 12);
    ASSERT_EQ(g.size(), 7u * 12u);
    for (const auto& p : g) EXPECT_NEAR(s.sigma(p), 0.0, 1e-12) << n;
    // eta = -pi/2 (first row) and +pi/2 (last row): the poles -c and +c of the third axis; the
    // other two coordinates are a cos(pi/2)^(1/n) in floating point (1e-17^(1/n), not 0).
    const double off = 1e-3 * s.semi_axes.maxCoeff();
    for (int j = 0; j < 12; ++j) {
      const Eigen::Vector3d lo = s.local(g[j]), hi = s.local(g[6 * 12 + j]);
      EXPECT_NEAR(lo[2], -s.semi_axes[2], 1e-15);
      EXPECT_NEAR(hi[2], s.semi_axes[2], 1e-15);
      EXPECT_LT(lo.head<2>().norm(), off);
      EXPECT_LT(hi.head<2>().norm(), off);
    }
    // eta = 0 (row 3): omega = -pi (j = 0) is -a on the first axis, omega = 0 (j = 6) +a, omega =
    // pi/2 (j = 9) +b on the second.
    EXPECT_NEAR(s.local(g[3 * 12 + 0])[0], -s.semi_axes[0], 1e-15);
    EXPECT_NEAR(s.local(g[3 * 12 + 6])[0], s.semi_axes[0], 1e-15);
    EXPECT_NEAR(s.local(g[3 * 12 + 9])[1], s.semi_axes[1], 1e-15);
    EXPECT_LT((s.local(g[3 * 12 + 6]) - Eigen::Vector3d(s.semi_axes[0], 0, 0)).norm(), off);
  }
  EXPECT_THROW(fg::surface_grid(body(1), 1, 12), std::invalid_argument);
  EXPECT_THROW(fg::surface_grid(body(1), 5, 0), std::invalid_argument);
}

}  // namespace

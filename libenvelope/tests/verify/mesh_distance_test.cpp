// Oracle: brute force. A dense barycentric grid on each triangle (and, for segments, a dense
// set of points along the segment): the exact distance is never above the grid's minimum, and
// within the grid's resolution below it.
#include "envelope/verify/mesh_distance.hpp"

#include <gtest/gtest.h>

#include <random>

namespace {

struct Tri {
  Eigen::Vector3d a, b, c;
};

Tri random_triangle(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return {{u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}};
}

// Minimum distance from x to a G-grid of the triangle; resolution: the grid's cell diameter.
double grid_distance(const Eigen::Vector3d& x, const Tri& t, int G, double* resolution) {
  double best = INFINITY;
  for (int i = 0; i <= G; ++i)
    for (int j = 0; i + j <= G; ++j) {
      const Eigen::Vector3d p = t.a + (double(i) / G) * (t.b - t.a) + (double(j) / G) * (t.c - t.a);
      best = std::min(best, (p - x).norm());
    }
  *resolution = std::max({(t.b - t.a).norm(), (t.c - t.a).norm(), (t.c - t.b).norm()}) / G;
  return best;
}

TEST(MeshDistance, PointTriangleAgainstBruteForce) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int c = 0; c < 300; ++c) {
    const Tri t = random_triangle(rng);
    const Eigen::Vector3d x(u(rng), u(rng), u(rng));
    const Eigen::Vector3d q = fg::closest_point_on_triangle(x, t.a, t.b, t.c);
    double res = 0;
    const double brute = grid_distance(x, t, 200, &res);
    EXPECT_LE((q - x).norm(), brute + 1e-12);
    EXPECT_GE((q - x).norm(), brute - res);
  }
}

TEST(MeshDistance, SegmentTriangleAgainstBruteForce) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int c = 0; c < 150; ++c) {
    const Tri t = random_triangle(rng);
    const Eigen::Vector3d p0(u(rng), u(rng), u(rng)), p1(u(rng), u(rng), u(rng));
    Eigen::Vector3d on_s, on_t;
    const double d = fg::closest_segment_triangle(p0, p1, t.a, t.b, t.c, on_s, on_t);
    EXPECT_NEAR((on_s - on_t).norm(), d, 1e-12);
    // Brute force: points along the segment, each against the triangle's exact closest point
    // (tested above), and the segment's resolution.
    const int S = 4000;
    double brute = INFINITY;
    for (int k = 0; k <= S; ++k) {
      const Eigen::Vector3d x = p0 + (double(k) / S) * (p1 - p0);
      brute = std::min(brute, (fg::closest_point_on_triangle(x, t.a, t.b, t.c) - x).norm());
    }
    EXPECT_LE(d, brute + 1e-12);
    EXPECT_GE(d, brute - (p1 - p0).norm() / S);
  }
}

TEST(MeshDistance, SegmentThroughTriangleIsZero) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  Eigen::Vector3d s, t;
  EXPECT_EQ(fg::closest_segment_triangle({0.2, 0.2, -1}, {0.2, 0.2, 1}, a, b, c, s, t), 0.0);
  EXPECT_NEAR(s.z(), 0.0, 1e-15);
}

TEST(MeshDistance, MeshIsTheNearestTriangle) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  fg::TriangleMesh m;
  for (int i = 0; i < 20; ++i) {
    const Tri t = random_triangle(rng);
    const int base = int(m.vertices.size());
    m.vertices.insert(m.vertices.end(), {t.a, t.b, t.c});
    m.triangles.emplace_back(base, base + 1, base + 2);
  }
  for (int c = 0; c < 50; ++c) {
    const Eigen::Vector3d x(u(rng), u(rng), u(rng));
    const fg::MeshDistance r = fg::mesh_distance(m, x, x);
    double best = INFINITY;
    for (const auto& tr : m.triangles)
      best = std::min(
          best,
          (fg::closest_point_on_triangle(x, m.vertices[tr[0]], m.vertices[tr[1]], m.vertices[tr[2]]) - x)
              .norm());
    EXPECT_EQ(r.distance, best);
    EXPECT_EQ(r.on_query, x);
  }
  EXPECT_THROW(fg::mesh_distance(fg::TriangleMesh{}, {0, 0, 0}, {0, 0, 0}), std::invalid_argument);
}

}  // namespace

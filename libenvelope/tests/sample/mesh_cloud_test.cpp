// Tests for envelope/sample/mesh_cloud.hpp on meshes made here: a cube (known angle-weighted corner
// normals), an icosahedron (convex: outward = away from the centre) and a twisted box given as
// an STL-like triangle soup (every corner repeated).
#include "envelope/sample/mesh_cloud.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

namespace {
using V = Eigen::Vector3d;

fg::TriangleMesh cube() {
  fg::TriangleMesh m;
  for (int i = 0; i < 8; ++i) m.vertices.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  // Counter-clockwise from outside.
  const int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : q) {
    m.triangles.emplace_back(f[0], f[1], f[2]);
    m.triangles.emplace_back(f[0], f[2], f[3]);
  }
  return m;
}

fg::TriangleMesh icosahedron(double radius, bool inward) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  fg::TriangleMesh m;
  for (V v : {V(-1, t, 0), V(1, t, 0), V(-1, -t, 0), V(1, -t, 0), V(0, -1, t), V(0, 1, t), V(0, -1, -t),
              V(0, 1, -t), V(t, 0, -1), V(t, 0, 1), V(-t, 0, -1), V(-t, 0, 1)})
    m.vertices.push_back(radius * v.normalized() + V(0.3, -0.2, 0.5));
  const int f[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                        {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                        {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (const auto& x : f) m.triangles.emplace_back(x[0], inward ? x[2] : x[1], inward ? x[1] : x[2]);
  return m;
}

// The twisted box of the fit tests as a soup: 3 fresh vertices per triangle.
fg::TriangleMesh twisted_soup() {
  const fg::TriangleMesh c = cube();
  fg::TriangleMesh m;
  for (const auto& t : c.triangles) {
    for (int k = 0; k < 3; ++k) {
      const V p = c.vertices[t[k]];
      const V s(0.06 * p.x(), 0.02 * p.y(), 0.003 * p.z());
      const double a = 4.0 * s.x();
      m.vertices.emplace_back(s.x(), std::cos(a) * s.y() - std::sin(a) * s.z(), std::sin(a) * s.y() + std::cos(a) * s.z());
    }
    const int b = int(m.vertices.size()) - 3;
    m.triangles.emplace_back(b, b + 1, b + 2);
  }
  return m;
}

double area(const fg::PointCloud& c) {
  double a = 0;
  for (const auto& f : c.faces) a += 0.5 * (c.points[f[1]] - c.points[f[0]]).cross(c.points[f[2]] - c.points[f[0]]).norm();
  return a;
}

// Every undirected edge in exactly two faces, traversed once each way (closed and oriented).
void expect_watertight(const fg::PointCloud& c) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& f : c.faces)
    for (int k = 0; k < 3; ++k) ++directed[{f[k], f[(k + 1) % 3]}];
  for (const auto& [e, n] : directed) {
    ASSERT_EQ(n, 1) << "edge " << e.first << "-" << e.second << " traversed twice the same way";
    ASSERT_EQ(directed.count({e.second, e.first}), 1u) << "boundary edge " << e.first << "-" << e.second;
  }
}

double longest_edge(const fg::PointCloud& c) {
  double L = 0;
  for (const auto& f : c.faces)
    for (int k = 0; k < 3; ++k) L = std::max(L, (c.points[f[k]] - c.points[f[(k + 1) % 3]]).norm());
  return L;
}

TEST(MeshCloud, CubeCornersGetTheAngleWeightedDiagonal) {
  const auto r = fg::mesh_cloud(cube());
  const auto& c = r.cloud;
  ASSERT_EQ(c.size(), 8u);
  ASSERT_EQ(c.faces.size(), 12u);
  for (std::size_t i = 0; i < c.size(); ++i) {
    // Each face meets a corner at 90 degrees in total however it is triangulated, so the normal
    // is the outward diagonal (area weights would tilt it towards the split corners).
    const V want = (c.points[i] - V(0.5, 0.5, 0.5)).normalized();
    EXPECT_NEAR((c.normals[i] - want).norm(), 0.0, 1e-12) << i;
  }
  expect_watertight(c);
}

TEST(MeshCloud, SoupIsWeldedToItsUniqueVertices) {
  const fg::TriangleMesh soup = twisted_soup();
  std::set<std::array<double, 3>> unique;
  for (const auto& p : soup.vertices) unique.insert({p.x(), p.y(), p.z()});
  const auto r = fg::mesh_cloud(soup);
  EXPECT_EQ(r.cloud.size(), unique.size());
  EXPECT_EQ(r.cloud.faces.size(), soup.triangles.size());
  EXPECT_EQ(r.input_triangles, soup.triangles.size());
  expect_watertight(r.cloud);
  EXPECT_EQ(r.cloud.comments, (std::vector<std::string>{"fghocbf sampler mesh-vertices max_edge 0", "fghocbf faces 12"}));
}

TEST(MeshCloud, InwardMeshIsOrientedAndNormalsPointOutward) {
  for (bool inward : {false, true}) {
    const auto r = fg::mesh_cloud(icosahedron(0.01, inward));
    EXPECT_EQ(r.triangles_flipped, inward ? 20u : 0u);
    const V centre(0.3, -0.2, 0.5);
    for (std::size_t i = 0; i < r.cloud.size(); ++i) {
      EXPECT_NEAR(r.cloud.normals[i].norm(), 1.0, 1e-12);
      // Convex and symmetric about each vertex: the vertex normal is the radial direction.
      EXPECT_NEAR((r.cloud.normals[i] - (r.cloud.points[i] - centre).normalized()).norm(), 0.0, 1e-9);
    }
    for (const auto& f : r.cloud.faces) {
      const auto& P = r.cloud.points;
      const V n = (P[f[1]] - P[f[0]]).cross(P[f[2]] - P[f[0]]);
      EXPECT_GT(n.dot((P[f[0]] + P[f[1]] + P[f[2]]) / 3 - centre), 0.0);
    }
  }
}

TEST(MeshCloud, SubdivisionRespectsMaxEdgeStaysWatertightAndOnTheSurface) {
  const fg::TriangleMesh ico = icosahedron(0.01, false);
  const auto base = fg::mesh_cloud(ico);
  const double L0 = longest_edge(base.cloud);
  for (double L : {0.9 * L0, 0.5 * L0, 0.3 * L0, 0.07 * L0, 0.011 * L0}) {
    fg::MeshCloudOptions o;
    o.max_edge = L;
    const auto r = fg::mesh_cloud(ico, o);
    EXPECT_LE(longest_edge(r.cloud), L) << L;
    expect_watertight(r.cloud);
    // Euler characteristic of a sphere, and the same surface (area; every vertex on a face plane).
    std::set<std::pair<int, int>> edges;
    for (const auto& f : r.cloud.faces)
      for (int k = 0; k < 3; ++k) edges.insert(std::minmax(f[k], f[(k + 1) % 3]));
    EXPECT_EQ(long(r.cloud.size()) - long(edges.size()) + long(r.cloud.faces.size()), 2);
    EXPECT_NEAR(area(r.cloud), area(base.cloud), 1e-10 * area(base.cloud));  // rounding of ~1e5 terms
    for (const auto& p : r.cloud.points) EXPECT_LE((p - V(0.3, -0.2, 0.5)).norm(), 0.01 * (1 + 1e-12));
    // Midpoints are added to the original vertices, which keep their indices.
    for (std::size_t i = 0; i < base.cloud.size(); ++i) EXPECT_EQ(r.cloud.points[i], base.cloud.points[i]);
    EXPECT_EQ(r.cloud.comments[1], "fghocbf faces " + std::to_string(r.cloud.faces.size()));
  }
  // A long thin box: edges of very different lengths (bisection and closure both used).
  fg::MeshCloudOptions o;
  o.max_edge = 0.004;
  const auto r = fg::mesh_cloud(twisted_soup(), o);
  EXPECT_LE(longest_edge(r.cloud), 0.004);
  expect_watertight(r.cloud);
  EXPECT_NEAR(area(r.cloud), area(fg::mesh_cloud(twisted_soup()).cloud), 1e-12);
}

TEST(MeshCloud, Deterministic) {
  fg::MeshCloudOptions o;
  o.max_edge = 0.003;
  const auto a = fg::mesh_cloud(twisted_soup(), o), b = fg::mesh_cloud(twisted_soup(), o);
  EXPECT_EQ(a.cloud.points, b.cloud.points);
  EXPECT_EQ(a.cloud.normals, b.cloud.normals);
  EXPECT_EQ(a.cloud.faces, b.cloud.faces);
}

// fg-sample's default: the split length as a fraction of the corners' bounding-box diagonal.
TEST(MeshCloud, MaxEdgeFractionSplitsToThatShareOfTheDiagonal) {
  const fg::TriangleMesh ico = icosahedron(0.01, false);
  Eigen::Vector3d lo = ico.vertices[0], hi = lo;
  for (const auto& v : ico.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  fg::MeshCloudOptions by_fraction, by_length;
  by_fraction.max_edge_fraction = 0.1;
  by_length.max_edge = 0.1 * (hi - lo).norm();
  const auto a = fg::mesh_cloud(ico, by_fraction), b = fg::mesh_cloud(ico, by_length);
  EXPECT_GT(a.cloud.faces.size(), ico.triangles.size());
  EXPECT_EQ(a.cloud.points, b.cloud.points);
  EXPECT_EQ(a.cloud.faces, b.cloud.faces);
  EXPECT_EQ(a.cloud.comments, b.cloud.comments);  // the length used is the one written
  fg::MeshCloudOptions both = by_length;
  both.max_edge_fraction = 0.1;
  EXPECT_THROW(fg::mesh_cloud(ico, both), std::invalid_argument);
  by_fraction.max_edge_fraction = -0.1;
  EXPECT_THROW(fg::mesh_cloud(ico, by_fraction), std::invalid_argument);
}

TEST(MeshCloud, RejectsBadOptionsAndEmptyMeshes) {
  fg::MeshCloudOptions o;
  o.max_edge = -1;
  EXPECT_THROW(fg::mesh_cloud(cube(), o), std::invalid_argument);
  o.max_edge = std::nan("");
  EXPECT_THROW(fg::mesh_cloud(cube(), o), std::invalid_argument);
  fg::TriangleMesh flat;
  flat.vertices = {V(0, 0, 0), V(1, 0, 0), V(2, 0, 0)};
  flat.triangles = {Eigen::Vector3i(0, 1, 2)};
  EXPECT_THROW(fg::mesh_cloud(flat), std::invalid_argument);
  EXPECT_THROW(fg::mesh_cloud(fg::TriangleMesh{}), std::invalid_argument);
}

}  // namespace

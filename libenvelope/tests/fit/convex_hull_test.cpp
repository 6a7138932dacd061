#include "envelope/fit/convex_hull.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/convex_hull_3.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <map>
#include <random>
#include <string>

#include "envelope/fit/cover_hexagon.hpp"
#include "envelope/fit/kmeans.hpp"
#include "envelope/core/mesh.hpp"

namespace {
using V = Eigen::Vector3d;

// The implementation before the prefilter (commit a7e519c), kept as the oracle: std::map dedupe
// (lowest index wins) and CGAL extreme_points_3 on every distinct point.
std::vector<int> reference_hull(const std::vector<V>& points) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  std::map<std::array<double, 3>, int> first;
  for (std::size_t i = 0; i < points.size(); ++i)
    first.emplace(std::array<double, 3>{points[i].x(), points[i].y(), points[i].z()}, static_cast<int>(i));
  std::vector<int> out;
  if (first.size() <= 4) {
    for (const auto& [p, i] : first) out.push_back(i);
  } else {
    std::vector<K::Point_3> pts;
    for (const auto& [p, i] : first) pts.emplace_back(p[0], p[1], p[2]);
    std::vector<K::Point_3> ext;
    CGAL::extreme_points_3(pts, std::back_inserter(ext));
    for (const auto& e : ext) {
      const auto it = first.find({e.x(), e.y(), e.z()});
      if (it != first.end()) out.push_back(it->second);
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

void expect_as_reference(const std::vector<V>& P, const std::string& what) {
  EXPECT_EQ(fg::convex_hull_vertices(P), reference_hull(P)) << what << ", " << P.size() << " points";
}

struct Rng {
  std::mt19937_64 g;
  explicit Rng(std::uint64_t seed) : g(seed) {}
  double u() { return fg::uniform01(g()); }  // [0, 1)
  double s() { return 2 * u() - 1; }         // [-1, 1)
  int i(int n) { return static_cast<int>(u() * n); }
};

TEST(ConvexHull, SameAsTheCgalPathOnRandomClouds) {
  Rng r(11);
  for (int t = 0; t < 60; ++t) {
    const int m = 5 + r.i(3000);
    const V scale(1.0, std::pow(10.0, -3 * r.u()), std::pow(10.0, -3 * r.u()));  // down to thin sheets
    const V offset(r.s() * std::pow(10.0, 4 * r.u()), r.s(), r.s());             // far from the origin
    std::vector<V> box, ball, sphere, shell;
    for (int k = 0; k < m; ++k) {
      const V a(r.s(), r.s(), r.s());
      box.push_back(offset + a.cwiseProduct(scale));
      ball.push_back(offset + (a.norm() <= 1 ? a : V(a / a.norm() * r.u())).cwiseProduct(scale));
      sphere.push_back(offset + a.normalized().cwiseProduct(scale));  // almost every point a vertex
      // Both faces of a thin curved plate (a blade cluster's shape): arc of radius 1, gap 1e-3.
      const double phi = 0.6 * r.s(), rad = 1.0 + (r.u() < 0.5 ? 0.0 : 1e-3);
      shell.push_back(offset + V(rad * std::sin(phi), 0.3 * r.s(), rad * std::cos(phi)));
    }
    // Copies of random points (hull vertices among them) before and after their originals.
    std::vector<V> copies = sphere;
    for (int k = 0; k < 1 + m / 10; ++k) {
      copies.push_back(sphere[r.i(m)]);
      copies.insert(copies.begin(), sphere[r.i(m)]);
    }
    expect_as_reference(copies, "sphere with copies");
    expect_as_reference(box, "box");
    expect_as_reference(ball, "ball");
    expect_as_reference(sphere, "sphere");
    expect_as_reference(shell, "shell");
  }
}

TEST(ConvexHull, SameAsTheCgalPathOnDegenerateSets) {
  Rng r(12);
  for (int t = 0; t < 40; ++t) {
    const int m = 1 + r.i(400);
    std::vector<V> plane, tilted, line, lattice, dups, zeros;
    const V a(r.s(), r.s(), r.s()), b(r.s(), r.s(), r.s()), o(r.s(), r.s(), r.s());
    const int g = 1 + r.i(5);
    for (int k = 0; k < m; ++k) {
      plane.push_back(V(r.s(), r.s(), 0.25));
      const int x = r.i(9) - 4, y = r.i(9) - 4;
      tilted.push_back(V(x, y, 3 - x - y));  // exactly coplanar (integers)
      line.push_back(r.u() < 0.5 ? V(r.i(20), 2.0 * r.i(20), 0) : o + r.u() * a);  // collinear / mixed
      lattice.push_back(V(r.i(g + 1), r.i(g + 1), r.i(g + 1)));    // faces full of coplanar, collinear points
      dups.push_back(V(r.i(3), r.i(4), r.u() < 0.5 ? 0.0 : 1.0));  // mostly repeats
      zeros.push_back(V(r.u() < 0.5 ? 0.0 : -0.0, r.u() < 0.5 ? 1.0 : -0.0, r.i(2)));
    }
    line.resize(std::min<std::size_t>(line.size(), 3 + r.i(6)));  // a mixed set of a few points
    std::vector<V> collinear;
    for (int k = 0; k < m; ++k) collinear.push_back(o + (r.i(50) / 7.0) * a);
    for (const auto& [P, what] : {std::pair{plane, "plane"},
                                  {tilted, "tilted plane"},
                                  {line, "line"},
                                  {collinear, "collinear"},
                                  {lattice, "lattice"},
                                  {dups, "duplicates"},
                                  {zeros, "signed zeros"}})
      expect_as_reference(P, what);
  }
  // Fewer than five distinct points, with repeats: all distinct ones, lowest index each.
  EXPECT_EQ(fg::convex_hull_vertices({V(1, 0, 0), V(1, 0, 0), V(0, 1, 0)}), (std::vector<int>{0, 2}));
  expect_as_reference({V(0, 0, 0), V(1, 0, 0), V(0, 1, 0), V(0, 0, 1), V(0, 0, 1), V(1, 0, 0)},
                      "tetrahedron");
  expect_as_reference({V(0.1, 0.1, 0.1), V(1, 0, 0), V(0, 1, 0), V(0, 0, 1), V(0, 0, 0)}, "tetrahedron + 1");
}

TEST(ConvexHull, PointsOneUlpAroundTheFacesOfACube) {
  // The prefilter's margin: points on a cube's faces are no vertices, points nudged one ulp
  // outwards are, points one ulp inwards are not; the interior is full of points to drop.
  Rng r(13);
  for (int t = 0; t < 20; ++t) {
    std::vector<V> P;
    const double c = 1.0 + 100 * r.u();
    for (int i = 0; i < 8; ++i) P.push_back(V(i & 1 ? c : -c, i & 2 ? c : -c, i & 4 ? c : -c));
    for (int k = 0; k < 2000; ++k) P.push_back(c * V(r.s(), r.s(), r.s()));
    for (int k = 0; k < 60; ++k) {
      V p = c * V(r.s(), r.s(), r.s());
      const int axis = r.i(3);
      const double side = r.u() < 0.5 ? -c : c;
      const int nudge = r.i(3) - 1;  // inwards, on, outwards
      p[axis] = nudge == 0 ? side : std::nextafter(side, nudge > 0 ? 2 * side : 0.0);
      P.push_back(p);
    }
    expect_as_reference(P, "cube faces");
  }
}

// A real blade: rotor37's mesh, points sampled on its triangles (the test's own sampler), split
// by normal k-means into K clusters; each cluster and its cover hexagon corners.
TEST(ConvexHull, SameAsTheCgalPathOnBladeClusters) {
  const fg::TriangleMesh mesh = fg::load_mesh(std::string(FG_SOURCE_DIR) + "/testdata/rotor37_blade.stl");
  Rng r(14);
  std::vector<double> cum;
  for (std::size_t t = 0; t < mesh.num_triangles(); ++t)
    cum.push_back((cum.empty() ? 0 : cum.back()) + mesh.area(t));
  std::vector<V> P, N;
  for (int k = 0; k < 20000; ++k) {
    const std::size_t t = std::upper_bound(cum.begin(), cum.end(), r.u() * cum.back()) - cum.begin();
    const auto& f = mesh.triangles[std::min(t, mesh.num_triangles() - 1)];
    double x = r.u(), y = r.u();
    if (x + y > 1) x = 1 - x, y = 1 - y;
    P.push_back(mesh.vertices[f[0]] + x * (mesh.vertices[f[1]] - mesh.vertices[f[0]]) +
                y * (mesh.vertices[f[2]] - mesh.vertices[f[0]]));
    N.push_back(mesh.normal(std::min(t, mesh.num_triangles() - 1)));
  }
  int clusters = 0;
  for (int K : {1, 6, 24}) {
    fg::KMeansOptions ko;
    ko.k = K, ko.alpha = 0.5;
    const auto km = fg::normal_kmeans(P, N, ko);
    std::vector<std::vector<V>> sets(K), hexagons(K);
    for (std::size_t i = 0; i < P.size(); ++i) {
      sets[km.labels[i]].push_back(P[i]);
      if (K == 6)
        for (const V& c : fg::cover_hexagon(P[i], N[i], 1e-3)) hexagons[km.labels[i]].push_back(c);
    }
    for (const auto& S : hexagons)
      if (!S.empty()) expect_as_reference(S, "cover hexagons of a blade cluster");
    for (const auto& S : sets) {
      if (S.empty()) continue;
      expect_as_reference(S, "blade cluster");
      ++clusters;
    }
  }
  EXPECT_GE(clusters, 25);
}

TEST(ConvexHull, ContainsTheMaximiserOfEveryDirection) {
  std::mt19937_64 g(5);
  auto u = [&] { return fg::uniform01(g()) - 0.5; };
  for (int t = 0; t < 20; ++t) {
    std::vector<V> P;
    for (int i = 0; i < 500; ++i) P.push_back(V(u(), 0.3 * u(), 0.05 * u()));
    const auto h = fg::convex_hull_vertices(P);
    ASSERT_TRUE(std::is_sorted(h.begin(), h.end()));
    for (int d = 0; d < 500; ++d) {  // brute force: the extreme point along d is a hull vertex
      const V dir = V(u(), u(), u()).normalized();
      int best = 0;
      for (int i = 1; i < 500; ++i)
        if (P[i].dot(dir) > P[best].dot(dir)) best = i;
      EXPECT_TRUE(std::binary_search(h.begin(), h.end(), best));
    }
  }
}

TEST(ConvexHull, CubeWithInteriorPoints) {
  std::vector<V> P;
  for (int i = 0; i < 8; ++i) P.push_back(V(i & 1, (i >> 1) & 1, (i >> 2) & 1));
  P.push_back(V(0.5, 0.5, 0.5));
  P.push_back(V(0.2, 0.3, 0.9));
  EXPECT_EQ(fg::convex_hull_vertices(P), (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_THROW(fg::convex_hull_vertices({}), std::invalid_argument);
  P[3].y() = std::nan("");
  EXPECT_THROW(fg::convex_hull_vertices(P), std::invalid_argument);
  P[3].y() = HUGE_VAL;
  EXPECT_THROW(fg::convex_hull_vertices(P), std::invalid_argument);
}

TEST(ConvexHull, CoplanarSetKeepsItsPolygon) {
  std::vector<V> P{V(0, 0, 0), V(1, 0, 0), V(1, 1, 0), V(0, 1, 0), V(0.5, 0.5, 0), V(0.2, 0.7, 0)};
  const auto h = fg::convex_hull_vertices(P);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(std::binary_search(h.begin(), h.end(), i));
}
}  // namespace

// Oracles: brute force over tessellations (vertex pairs: inscribed vertices lie on the surfaces,
// so the minimum vertex distance is an upper bound within two edge lengths of the truth), the
// optimality condition of the closest pair, and an inside vertex for intersecting pairs.
#include "geometry/clearance.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "geometry/tessellate.hpp"

namespace {

fg::SuperEllipsoid random_body(std::mt19937_64& rng, const Eigen::Vector3d& c) {
  std::uniform_real_distribution<double> U(-1.0, 1.0), S(0.01, 0.05);
  const double exps[] = {1.0, 1.5, 2.0, 3.0, 4.0};
  fg::SuperEllipsoid s;
  s.center = c;
  s.rotation = Eigen::Quaterniond(U(rng), U(rng), U(rng), U(rng)).normalized().toRotationMatrix();
  s.semi_axes = Eigen::Vector3d(S(rng), S(rng), S(rng));
  s.exponent = exps[rng() % 5];
  return s;
}

double max_edge(const fg::TriangleMesh& m) {
  double e = 0;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) e = std::max(e, (m.vertices[t[k]] - m.vertices[t[(k + 1) % 3]]).norm());
  return e;
}

TEST(Clearance, MatchesBruteForceOnTessellations) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int separated = 0, intersecting = 0;
  for (int k = 0; k < 40; ++k) {
    const fg::SuperEllipsoid a = random_body(rng, Eigen::Vector3d::Zero());
    const fg::SuperEllipsoid b = random_body(rng, Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized() * 0.07);
    const fg::ClearanceResult r = fg::superellipsoid_clearance(a, b);
    const fg::TriangleMesh ma = fg::tessellate(a, 4), mb = fg::tessellate(b, 4);
    double bf = 1e9;
    bool vertex_inside = false;
    for (const auto& p : ma.vertices) {
      if (b.sigma(p) < 0) vertex_inside = true;
      for (const auto& q : mb.vertices) bf = std::min(bf, (p - q).norm());
    }
    for (const auto& q : mb.vertices)
      if (a.sigma(q) < 0) vertex_inside = true;
    if (vertex_inside) {
      EXPECT_EQ(r.status, fg::ClearanceResult::Status::intersecting) << k;
      EXPECT_EQ(r.distance, 0.0);
      ++intersecting;
      continue;
    }
    if (r.status == fg::ClearanceResult::Status::intersecting) continue;  // overlap between vertices
    ASSERT_EQ(r.status, fg::ClearanceResult::Status::separated) << k;
    ++separated;
    const double e = std::max(max_edge(ma), max_edge(mb));
    EXPECT_LE(r.distance, bf + 1e-12);
    EXPECT_GE(r.distance, bf - 2 * e);
    // Closest points on the surfaces, at the reported distance, and the separating plane
    // through them normal to (b - a) supports both bodies.
    EXPECT_NEAR(a.sigma(r.point_a), 0.0, 1e-6);
    EXPECT_NEAR(b.sigma(r.point_b), 0.0, 1e-6);
    EXPECT_NEAR((r.point_a - r.point_b).norm(), r.distance, 1e-9);
    const Eigen::Vector3d n = (r.point_b - r.point_a).normalized();
    EXPECT_NEAR(a.support(n), n.dot(r.point_a), 1e-9);
    EXPECT_NEAR(-b.support(-n), n.dot(r.point_b), 1e-9);
    EXPECT_LE(r.distance - r.lower_bound, 1e-10);
  }
  EXPECT_GT(separated, 10);
  EXPECT_GT(intersecting, 3);
}

TEST(Clearance, SpheresClosedForm) {
  fg::SuperEllipsoid a, b;
  a.semi_axes = b.semi_axes = Eigen::Vector3d::Constant(0.5);
  b.center = {2.0, 0.0, 0.0};
  const auto r = fg::superellipsoid_clearance(a, b);
  EXPECT_EQ(r.status, fg::ClearanceResult::Status::separated);
  EXPECT_NEAR(r.distance, 1.0, 1e-10);
  b.center = {0.9, 0.0, 0.0};
  EXPECT_EQ(fg::superellipsoid_clearance(a, b).status, fg::ClearanceResult::Status::intersecting);
  // Boxes (n = 4) face to face along x: gap 2 - 2 * 0.5.
  a.exponent = b.exponent = 4.0;
  b.center = {2.0, 0.1, 0.0};  // rounded edges: the true gap exceeds 1 by about 1.25e-9
  const auto box = fg::superellipsoid_clearance(a, b);
  EXPECT_NEAR(box.distance, 1.0 + 1.25e-9, 1e-10);
  EXPECT_EQ(box.status, fg::ClearanceResult::Status::separated);
}

}  // namespace

// Oracle: brute force over every primitive with the direct double-precision intersectors
// (super-ellipsoids: intersect_ray_superellipsoid, itself tested against ray marching;
// triangles: a plane/barycentric test written here).
#include "envelope/verify/embree_scene.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "geometry/ray_superellipsoid.hpp"
#include "test_meshes.hpp"

namespace {

std::vector<fg::SuperEllipsoid> envelope(std::mt19937_64& rng, int count) {
  std::uniform_real_distribution<double> U(-1.0, 1.0), S(0.05, 0.3);
  std::vector<fg::SuperEllipsoid> env;
  for (int i = 0; i < count; ++i) {
    fg::SuperEllipsoid s;
    s.center = Eigen::Vector3d(U(rng), U(rng), U(rng));
    s.rotation = Eigen::Quaterniond(U(rng), U(rng), U(rng), U(rng)).normalized().toRotationMatrix();
    s.semi_axes = Eigen::Vector3d(S(rng), S(rng), S(rng));
    s.exponent = 1.0 + (i % 4);
    env.push_back(s);
  }
  return env;
}

double brute_triangle(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const fg::TriangleMesh& m, double tmax) {
  double best = INFINITY;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double den = n.dot(d);
    if (den == 0) continue;
    const double tt = n.dot(a - o) / den;
    if (tt < 0 || tt > tmax) continue;
    const Eigen::Vector3d p = o + tt * d;
    // Inside test by signed areas.
    const double s0 = (b - a).cross(p - a).dot(n), s1 = (c - b).cross(p - b).dot(n), s2 = (a - c).cross(p - c).dot(n);
    if (s0 >= 0 && s1 >= 0 && s2 >= 0) best = std::min(best, tt);
  }
  return best;
}

TEST(EmbreeScene, EnvelopeHitsAndIntervalsMatchBruteForce) {
  std::mt19937_64 rng(5);
  const auto env = envelope(rng, 12);
  const fg::RayScene scene(nullptr, &env);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int hits = 0;
  std::vector<fg::SceneInterval> iv;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d o = Eigen::Vector3d(U(rng), U(rng), U(rng)) * 2.0;
    const Eigen::Vector3d d = (Eigen::Vector3d(U(rng), U(rng), U(rng)) - o).normalized();
    double best = INFINITY;
    std::vector<fg::SceneInterval> expect;
    for (std::size_t j = 0; j < env.size(); ++j) {
      const auto r = fg::intersect_ray_superellipsoid(env[j], o, d);
      if (!r.hit || r.t_exit < 0) continue;
      best = std::min(best, r.t_enter >= 0 ? r.t_enter : r.t_exit);
      expect.push_back({std::max(0.0, r.t_enter), std::min(10.0, r.t_exit), j});
    }
    const fg::SceneHit h = scene.first_hit(o, d, 0.0, 10.0);
    if (std::isfinite(best)) {
      ++hits;
      ASSERT_EQ(h.kind, fg::SceneHit::Kind::envelope);
      EXPECT_NEAR(h.t, best, 1e-12);
    } else {
      EXPECT_EQ(h.kind, fg::SceneHit::Kind::none);
    }
    scene.envelope_intervals(o, d, 0.0, 10.0, iv);
    ASSERT_EQ(iv.size(), expect.size());
    std::sort(expect.begin(), expect.end(), [](auto& a, auto& b) { return a.t_enter < b.t_enter; });
    for (std::size_t i = 0; i < iv.size(); ++i) {
      EXPECT_EQ(iv[i].superellipsoid, expect[i].superellipsoid);
      EXPECT_EQ(iv[i].t_enter, expect[i].t_enter);
      EXPECT_EQ(iv[i].t_exit, expect[i].t_exit);
    }
  }
  EXPECT_GT(hits, 500);
}

TEST(EmbreeScene, MeshHitsMatchBruteForceAndTessellationIsInside) {
  std::mt19937_64 rng(9);
  const auto env = envelope(rng, 4);
  const fg::TriangleMesh mesh = fgtest::box({-0.5, -0.4, -0.3}, {0.5, 0.4, 0.3}, 5);
  const fg::RayScene exact(&mesh, &env);
  fg::RaySceneOptions o3;
  o3.envelope_as_triangles = true;
  o3.tessellation_level = 4;
  const fg::RayScene tess(nullptr, &env, o3);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int mesh_hits = 0, tess_hits = 0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d o = Eigen::Vector3d(U(rng), U(rng), U(rng)) * 2.0;
    const Eigen::Vector3d d = (Eigen::Vector3d(U(rng), U(rng), U(rng)) * 0.5 - o).normalized();
    const double bt = brute_triangle(o, d, mesh, 10.0);
    const fg::SceneHit h = exact.first_hit(o, d, 0.0, 10.0, fg::RayScene::Target::mesh);
    if (std::isfinite(bt)) {
      ++mesh_hits;
      ASSERT_EQ(h.kind, fg::SceneHit::Kind::mesh);
      EXPECT_NEAR(h.t, bt, 1e-12);
    }
    // All: the nearer of mesh and envelope.
    const fg::SceneHit ha = exact.first_hit(o, d, 0.0, 10.0);
    const fg::SceneHit he = exact.first_hit(o, d, 0.0, 10.0, fg::RayScene::Target::envelope);
    if (std::isfinite(std::min(h.t, he.t))) {
      EXPECT_NEAR(ha.t, std::min(h.t, he.t), 1e-12);
    } else {
      EXPECT_EQ(ha.kind, fg::SceneHit::Kind::none);
    }
    // The tessellation is inscribed: its hit is never nearer than the exact surface (origins
    // outside), and close to it.
    const fg::SceneHit ht = tess.first_hit(o, d, 0.0, 10.0);
    bool inside = false;
    for (const auto& s : env) inside = inside || s.sigma(o) <= 0;
    if (ht.kind == fg::SceneHit::Kind::envelope && !inside) {
      ++tess_hits;
      EXPECT_GE(ht.t, he.t - 1e-6);
    }
  }
  EXPECT_GT(mesh_hits, 300);
  EXPECT_GT(tess_hits, 100);
}

TEST(EmbreeScene, UnionLength) {
  std::vector<fg::SceneInterval> iv{{0.5, 1.0, 0}, {0.0, 0.2, 1}, {0.8, 1.5, 2}, {0.1, 0.3, 3}};
  EXPECT_DOUBLE_EQ(fg::union_length(iv, 0.0, 10.0), 0.3 + 1.0);
  EXPECT_DOUBLE_EQ(fg::union_length(iv, 0.25, 1.2), 0.05 + 0.7);
}

}  // namespace

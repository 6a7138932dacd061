#include "envelope/fit_envelope.hpp"

#include <gtest/gtest.h>

#include <random>

#include "envelope/cover_hexagon.hpp"
#include "envelope/kmeans.hpp"
#include "synthetic_shell.hpp"

namespace {
using fgtest::V;

// Independent check: dense random points on every triangle, each inside SOME super-ellipsoid.
long points_outside(const fgtest::Shell& s, const std::vector<fg::SuperEllipsoid>& env, int per_triangle) {
  std::mt19937_64 g(12345);
  long out = 0;
  for (const auto& t : s.triangles)
    for (int k = 0; k < per_triangle; ++k) {
      double u = fg::uniform01(g()), v = fg::uniform01(g());
      if (u + v > 1) u = 1 - u, v = 1 - v;
      const V p = t[0] + u * (t[1] - t[0]) + v * (t[2] - t[0]);
      double best = 1e300;
      for (const auto& se : env) best = std::min(best, se.level(p));
      if (best > 1.0) ++out;
    }
  return out;
}

TEST(FitEnvelope, CoverMarginCoversTheWholeMeshForEveryMethod) {
  const fgtest::Shell s = fgtest::make_shell();
  for (auto m : {fg::FitMethod::paper, fg::FitMethod::optimal, fg::FitMethod::sphere, fg::FitMethod::mvse})
    for (int K : {2, 4, 6}) {
      fg::KMeansOptions ko;
      ko.k = K, ko.alpha = m == fg::FitMethod::sphere || m == fg::FitMethod::mvse ? 0.0 : 0.4;
      const auto km = fg::normal_kmeans(s.points, s.normals, ko);
      fg::FitEnvelopeOptions fo;
      fo.fit.method = m;
      fo.fit.evaluations = 40;
      fo.cover_radius = s.cover_radius;
      const auto r = fg::fit_envelope(s.points, s.normals, km.labels, fo);
      ASSERT_EQ(r.status, fg::FitEnvelopeResult::Status::ok);
      ASSERT_LE(r.max_level, 1 - 1e-9);
      EXPECT_EQ(points_outside(s, r.superellipsoids, 400), 0) << "method " << int(m) << " K " << K;
      double total = 0;
      for (const auto& se : r.superellipsoids) total += se.volume();
      EXPECT_DOUBLE_EQ(total, r.total_volume);
    }
}

TEST(FitEnvelope, EveryPointAndHexagonCornerInsideItsOwnCluster) {
  const fgtest::Shell s = fgtest::make_shell();
  fg::KMeansOptions ko;
  ko.k = 5, ko.alpha = 0.5;
  const auto km = fg::normal_kmeans(s.points, s.normals, ko);
  fg::FitEnvelopeOptions fo;
  fo.cover_radius = s.cover_radius;
  fo.fit.evaluations = 40;
  const auto r = fg::fit_envelope(s.points, s.normals, km.labels, fo);
  ASSERT_EQ(r.status, fg::FitEnvelopeResult::Status::ok);
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const auto& se = r.superellipsoids[km.labels[i]];
    ASSERT_LE(se.level(s.points[i]), 1 - 1e-9);
    for (const auto& c : fg::cover_hexagon(s.points[i], s.normals[i], s.cover_radius)) ASSERT_LE(se.level(c), 1 - 1e-9);
  }
  // The measured thickness of the shell is its wall (3 mm), give or take the twist.
  EXPECT_TRUE(r.thickness_measured);
  EXPECT_NEAR(r.thickness, 0.003, 0.0005);
}

TEST(FitEnvelope, DeterministicSerialOrParallel) {
  const fgtest::Shell s = fgtest::make_shell();
  fg::KMeansOptions ko;
  ko.k = 4, ko.alpha = 0.3;
  const auto km = fg::normal_kmeans(s.points, s.normals, ko);
  fg::FitEnvelopeOptions fo;
  fo.fit.evaluations = 30;
  fo.cover_radius = s.cover_radius;
  const auto a = fg::fit_envelope(s.points, s.normals, km.labels, fo);
  fo.parallel = false;
  const auto b = fg::fit_envelope(s.points, s.normals, km.labels, fo);
  ASSERT_EQ(a.superellipsoids.size(), b.superellipsoids.size());
  for (std::size_t k = 0; k < a.superellipsoids.size(); ++k) {
    EXPECT_EQ(a.superellipsoids[k].center, b.superellipsoids[k].center);
    EXPECT_EQ(a.superellipsoids[k].semi_axes, b.superellipsoids[k].semi_axes);
    EXPECT_EQ(a.superellipsoids[k].rotation, b.superellipsoids[k].rotation);
  }
}

TEST(FitEnvelope, RejectsDegenerateClustersAndLabels) {
  const fgtest::Shell s = fgtest::make_shell();
  std::vector<int> labels(s.points.size(), 0);
  labels[0] = 1;  // a single-point cluster
  EXPECT_THROW(fg::fit_envelope(s.points, s.normals, labels, {}), std::invalid_argument);
  labels[0] = -1;
  EXPECT_THROW(fg::fit_envelope(s.points, s.normals, labels, {}), std::invalid_argument);
  std::vector<V> P{V(0, 0, 0), V(1, 0, 0), V(2, 0, 0), V(3, 0, 0)}, N(4, V(0, 0, 1));
  EXPECT_THROW(fg::fit_envelope(P, N, {0, 0, 0, 0}, {}), std::invalid_argument);  // collinear
  fg::FitEnvelopeOptions fo;
  fo.fit.thickness = -1;
  EXPECT_THROW(fg::fit_envelope(s.points, s.normals, std::vector<int>(s.points.size(), 0), fo), std::invalid_argument);
  EXPECT_THROW(fg::fit_envelope({}, {}, {}, {}), std::invalid_argument);
}

TEST(CoverHexagon, ContainsTheDiscInThePlane) {
  std::mt19937_64 g(3);
  for (int t = 0; t < 200; ++t) {
    const V n = V(fg::uniform01(g()) - 0.5, fg::uniform01(g()) - 0.5, fg::uniform01(g()) - 0.5).normalized();
    const V p(fg::uniform01(g()), fg::uniform01(g()), fg::uniform01(g()));
    const double r = 0.001 + 0.01 * fg::uniform01(g());
    const auto h = fg::cover_hexagon(p, n, r);
    for (const auto& c : h) EXPECT_NEAR((c - p).dot(n), 0.0, 1e-15);
    // Inscribed radius of the hexagon = distance from p to each edge's midpoint >= r.
    for (int k = 0; k < 6; ++k) EXPECT_GE((0.5 * (h[k] + h[(k + 1) % 6]) - p).norm(), r * (1 - 1e-12));
  }
}
}  // namespace

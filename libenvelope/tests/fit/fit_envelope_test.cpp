#include "envelope/fit/fit_envelope.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include <map>
#include <random>
#include <set>

#include "envelope/fit/cover_hexagon.hpp"
#include "envelope/fit/kmeans.hpp"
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
  fo.fit.thickness = 0;
  for (double g : {1.0, -1e-3, std::nan("")}) {
    fo.refine_min_gain = g;
    EXPECT_THROW(fg::fit_envelope(s.points, s.normals, std::vector<int>(s.points.size(), 0), fo), std::invalid_argument)
        << g;
  }
}

// The shell as an indexed mesh: exact duplicate corners welded, one unit normal per vertex.
struct Indexed {
  std::vector<V> points, normals;
  std::vector<std::array<int, 3>> faces;
};
Indexed indexed_shell() {
  const fgtest::Shell s = fgtest::make_shell();
  Indexed m;
  std::map<std::array<double, 3>, int> id;
  std::vector<V> nsum;
  for (const auto& t : s.triangles) {
    std::array<int, 3> f{};
    const V n = (t[1] - t[0]).cross(t[2] - t[0]).normalized();
    for (int k = 0; k < 3; ++k) {
      const auto [it, fresh] = id.emplace(std::array<double, 3>{t[k].x(), t[k].y(), t[k].z()}, int(m.points.size()));
      if (fresh) m.points.push_back(t[k]), nsum.push_back(V::Zero());
      nsum[it->second] += n;
      f[k] = it->second;
    }
    m.faces.push_back(f);
  }
  for (const auto& n : nsum) m.normals.push_back(n.normalized());
  return m;
}

// Dense barycentric samples of triangle (a, b, c), corners and edges included.
std::vector<V> on_triangle(const V& a, const V& b, const V& c, int m) {
  std::vector<V> out;
  for (int i = 0; i <= m; ++i)
    for (int j = 0; i + j <= m; ++j) out.push_back(a + (double(i) / m) * (b - a) + (double(j) / m) * (c - a));
  return out;
}

// Independent owner: majority label, else the label with the nearest own-point centroid.
int owner_of(const std::vector<V>& P, const std::vector<int>& L, const std::array<int, 3>& f) {
  const int a = L[f[0]], b = L[f[1]], c = L[f[2]];
  if (a == b || a == c) return a;
  if (b == c) return b;
  const V g = (P[f[0]] + P[f[1]] + P[f[2]]) / 3.0;
  int best = -1;
  double bd = 0;
  for (int l : {std::min({a, b, c}), a + b + c - std::min({a, b, c}) - std::max({a, b, c}), std::max({a, b, c})}) {
    V m = V::Zero();
    double cnt = 0;
    for (std::size_t i = 0; i < P.size(); ++i)
      if (L[i] == l) m += P[i], cnt += 1;
    const double d = (m / cnt - g).squaredNorm();
    if (best < 0 || d < bd) best = l, bd = d;
  }
  return best;
}

TEST(FitEnvelope, FacesEveryTriangleInsideItsOwnersSuperEllipsoid) {
  const Indexed m = indexed_shell();
  for (auto method : {fg::FitMethod::paper, fg::FitMethod::optimal, fg::FitMethod::sphere, fg::FitMethod::mvse})
    for (int K : {2, 3, 5}) {
      fg::KMeansOptions ko;
      ko.k = K, ko.alpha = 0.3;
      const auto km = fg::normal_kmeans(m.points, m.normals, ko);
      fg::FitEnvelopeOptions fo;
      fo.fit.method = method;
      fo.fit.evaluations = 30;
      fo.fit.thickness = 0.003;
      fo.faces = &m.faces;
      const auto r = fg::fit_envelope(m.points, m.normals, km.labels, fo);
      ASSERT_EQ(r.status, fg::FitEnvelopeResult::Status::ok);
      std::map<int, std::size_t> slot;
      for (std::size_t k = 0; k < r.labels.size(); ++k) slot[r.labels[k]] = k;
      long owned = 0;
      for (long c : r.faces) owned += c;
      EXPECT_EQ(owned, long(m.faces.size()));
      for (const auto& f : m.faces) {
        const auto& se = r.superellipsoids[slot.at(owner_of(m.points, km.labels, f))];
        for (const V& p : on_triangle(m.points[f[0]], m.points[f[1]], m.points[f[2]], 12))
          ASSERT_LE(se.level(p), 1.0) << "method " << int(method) << " K " << K;
      }
      EXPECT_EQ(points_outside(fgtest::make_shell(), r.superellipsoids, 200), 0);
    }
}

// The oracle above is not vacuous: fitted to the points alone, straddling triangles poke out.
TEST(FitEnvelope, WithoutFacesStraddlingTrianglesAreNotEnclosed) {
  const Indexed m = indexed_shell();
  fg::KMeansOptions ko;
  ko.k = 5, ko.alpha = 0.3;
  const auto km = fg::normal_kmeans(m.points, m.normals, ko);
  fg::FitEnvelopeOptions fo;
  fo.fit.evaluations = 30;
  fo.fit.thickness = 0.003;
  const auto r = fg::fit_envelope(m.points, m.normals, km.labels, fo);
  ASSERT_EQ(r.status, fg::FitEnvelopeResult::Status::ok);
  long outside = 0;
  for (const auto& f : m.faces) {
    bool in_one = false;
    for (const auto& se : r.superellipsoids) {
      bool all = true;
      for (int v : f) all = all && se.level(m.points[v]) <= 1.0;
      in_one = in_one || all;
    }
    outside += !in_one;
  }
  EXPECT_GT(outside, 0);
}

TEST(FitEnvelope, FacesOfRandomTriangleSoupsAreEnclosed) {
  std::mt19937_64 g(77);
  auto u = [&] { return fg::uniform01(g()); };
  for (int trial = 0; trial < 40; ++trial) {
    // Four blobs of points; triangles join random vertices, often of different blobs.
    std::vector<V> P, N;
    for (int b = 0; b < 4; ++b) {
      const V c(0.1 * b, 0.05 * (b % 2), 0.02 * u());
      for (int i = 0; i < 15; ++i) {
        P.push_back(c + V(0.02 * u(), 0.02 * u(), 0.005 * u()));
        N.push_back(V(u() - 0.5, u() - 0.5, 1.0).normalized());
      }
    }
    std::vector<std::array<int, 3>> F;
    const int n = int(P.size());
    while (F.size() < 30) {
      const int a = int(u() * n) % n, b = int(u() * n) % n, c = int(u() * n) % n;
      if (a != b && b != c && a != c) F.push_back({a, b, c});
    }
    fg::KMeansOptions ko;
    ko.k = 2 + trial % 3, ko.alpha = 0.0, ko.seed = std::uint64_t(trial);
    const auto km = fg::normal_kmeans(P, N, ko);
    fg::FitEnvelopeOptions fo;
    fo.fit.method = trial % 2 ? fg::FitMethod::optimal : fg::FitMethod::sphere;
    fo.fit.evaluations = 20;
    fo.fit.thickness = 0.005;
    fo.faces = &F;
    const auto r = fg::fit_envelope(P, N, km.labels, fo);
    ASSERT_EQ(r.status, fg::FitEnvelopeResult::Status::ok);
    std::map<int, std::size_t> slot;
    for (std::size_t k = 0; k < r.labels.size(); ++k) slot[r.labels[k]] = k;
    for (const auto& f : F) {
      const auto& se = r.superellipsoids[slot.at(owner_of(P, km.labels, f))];
      for (const V& p : on_triangle(P[f[0]], P[f[1]], P[f[2]], 8)) ASSERT_LE(se.level(p), 1.0) << "trial " << trial;
    }
    for (std::size_t i = 0; i < P.size(); ++i)
      ASSERT_LE(r.superellipsoids[slot.at(km.labels[i])].level(P[i]), 1 - 1e-9);
  }
}

TEST(FitEnvelope, EnclosureSetsMatchABruteForceConstruction) {
  const Indexed m = indexed_shell();
  fg::KMeansOptions ko;
  ko.k = 4, ko.alpha = 0.5;
  const auto km = fg::normal_kmeans(m.points, m.normals, ko);
  const int K = 1 + *std::max_element(km.labels.begin(), km.labels.end());
  // Points only.
  auto sets = fg::enclosure_sets(m.points, m.normals, km.labels, {});
  ASSERT_EQ(int(sets.size()), K);
  for (int l = 0; l < K; ++l) {
    std::vector<V> want;
    for (std::size_t i = 0; i < m.points.size(); ++i)
      if (km.labels[i] == l) want.push_back(m.points[i]);
    EXPECT_EQ(sets[l], want);
  }
  // Cover hexagons.
  fg::FitEnvelopeOptions fo;
  fo.cover_radius = 0.001;
  sets = fg::enclosure_sets(m.points, m.normals, km.labels, fo);
  for (int l = 0; l < K; ++l) {
    std::vector<V> want;
    for (std::size_t i = 0; i < m.points.size(); ++i)
      if (km.labels[i] == l)
        for (const V& c : fg::cover_hexagon(m.points[i], m.normals[i], 0.001)) want.push_back(c);
    EXPECT_EQ(sets[l], want);
  }
  // Faces: own points plus the owned faces' vertices, as sets.
  fo.cover_radius = 0.0;
  fo.faces = &m.faces;
  sets = fg::enclosure_sets(m.points, m.normals, km.labels, fo);
  std::vector<std::set<int>> want(K);
  for (std::size_t i = 0; i < m.points.size(); ++i) want[km.labels[i]].insert(int(i));
  for (const auto& f : m.faces)
    for (int v : f) want[owner_of(m.points, km.labels, f)].insert(v);
  bool straddling = false;
  for (int l = 0; l < K; ++l) {
    ASSERT_EQ(sets[l].size(), want[l].size()) << "label " << l;
    std::set<std::array<double, 3>> got, exp;
    for (const V& p : sets[l]) got.insert({p.x(), p.y(), p.z()});
    for (int i : want[l]) exp.insert({m.points[i].x(), m.points[i].y(), m.points[i].z()});
    EXPECT_EQ(got, exp);
    straddling = straddling || sets[l].size() > std::size_t(std::count(km.labels.begin(), km.labels.end(), l));
  }
  EXPECT_TRUE(straddling);  // the test exercises foreign vertices
  // face_owners agrees with the independent rule.
  const auto own = fg::face_owners(m.points, km.labels, m.faces);
  for (std::size_t f = 0; f < m.faces.size(); ++f) EXPECT_EQ(own[f], owner_of(m.points, km.labels, m.faces[f]));
}

TEST(FitEnvelope, FacesRejectBadIndicesAndACoverRadius) {
  const Indexed m = indexed_shell();
  std::vector<int> labels(m.points.size(), 0);
  fg::FitEnvelopeOptions fo;
  fo.fit.thickness = 0.003;
  std::vector<std::array<int, 3>> bad = m.faces;
  bad.back()[2] = int(m.points.size());
  fo.faces = &bad;
  EXPECT_THROW(fg::fit_envelope(m.points, m.normals, labels, fo), std::invalid_argument);
  bad.back()[2] = -1;
  EXPECT_THROW(fg::enclosure_sets(m.points, m.normals, labels, fo), std::invalid_argument);
  fo.faces = &m.faces;
  fo.cover_radius = 0.001;
  EXPECT_THROW(fg::fit_envelope(m.points, m.normals, labels, fo), std::invalid_argument);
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

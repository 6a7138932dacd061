// fit_superellipsoid's optimal mode is never larger than any baseline (paper, mvse,
// sphere) on the same cluster, and every point and triangle stays inside its owner. Oracles:
// the baselines themselves, fitted by fit_envelope on the very same labels; the enclosure is
// re-checked here from the written shapes (face owners recomputed, every vertex of every
// triangle tested in its owner: a convex super-ellipsoid holding the corners holds the triangle).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <random>
#include <string>

#include "envelope/core/blade_scene.hpp"
#include "envelope/core/mesh.hpp"
#include "envelope/fit/fit_envelope.hpp"
#include "envelope/fit/kmeans.hpp"
#include "envelope/sample/mesh_cloud.hpp"

namespace {

constexpr double kRel = 1e-12;  // floating noise only

struct Counts {
  long clusters = 0, compared = 0, outside = 0;
};

// Points of label l inside superellipsoids[l's slot], and every face vertex inside its owner.
long outside(const fg::PointCloud& c, const std::vector<int>& labels, const fg::FitEnvelopeResult& r) {
  std::vector<int> slot(r.labels.empty() ? 0 : static_cast<std::size_t>(r.labels.back()) + 1, -1);
  for (std::size_t i = 0; i < r.labels.size(); ++i) slot[r.labels[i]] = static_cast<int>(i);
  long out = 0;
  for (std::size_t i = 0; i < c.points.size(); ++i)
    if (!(r.superellipsoids[slot[labels[i]]].level(c.points[i]) <= 1.0 - 1e-9)) ++out;
  const std::vector<int> owner = fg::face_owners(c.points, labels, c.faces);
  for (std::size_t f = 0; f < c.faces.size(); ++f) {
    bool in = true;
    for (int v : c.faces[f]) in = in && r.superellipsoids[slot[owner[f]]].level(c.points[v]) <= 1.0 - 1e-9;
    if (!in) ++out;
  }
  return out;
}

const char* name(fg::FitMethod m) {
  return m == fg::FitMethod::paper  ? "paper"
         : m == fg::FitMethod::mvse ? "mvse"
         : m == fg::FitMethod::mvee ? "mvee"
                                    : "sphere";
}

// Fits every method on the same labels and checks optimal <= each baseline per cluster.
void check_cloud(const fg::PointCloud& c, int K, const std::string& what, Counts& n) {
  fg::KMeansOptions ko;
  ko.k = K, ko.alpha = 0.0, ko.seed = 1;
  const auto km = fg::normal_kmeans(c.points, c.normals, ko);
  fg::FitEnvelopeOptions fo;
  fo.faces = &c.faces;
  fo.fit.method = fg::FitMethod::optimal;
  const auto opt = fg::fit_envelope(c.points, c.normals, km.labels, fo);
  ASSERT_EQ(opt.status, fg::FitEnvelopeResult::Status::ok) << what;
  EXPECT_EQ(outside(c, km.labels, opt), 0) << what << " optimal";
  n.clusters += static_cast<long>(opt.superellipsoids.size());
  for (auto m : {fg::FitMethod::paper, fg::FitMethod::mvse, fg::FitMethod::sphere}) {
    fo.fit.method = m;
    fo.fit.thickness = opt.thickness;  // the same t (paper needs it; optimal measured it)
    const auto b = fg::fit_envelope(c.points, c.normals, km.labels, fo);
    ASSERT_EQ(b.status, fg::FitEnvelopeResult::Status::ok) << what;
    ASSERT_EQ(b.labels, opt.labels);
    for (std::size_t i = 0; i < b.superellipsoids.size(); ++i) {
      ++n.compared;
      EXPECT_LE(opt.superellipsoids[i].volume(), b.superellipsoids[i].volume() * (1 + kRel))
          << what << " cluster " << opt.labels[i] << " loses to " << name(m);
    }
    EXPECT_LE(opt.total_volume, b.total_volume * (1 + kRel)) << what;
  }
  fo.fit.thickness = 0.0;
}

std::string testdata(const std::string& name) {
  const char* src = std::getenv("FG_SOURCE_DIR");
  return std::string(src ? src : FG_SOURCE_DIR) + "/testdata/" + name;
}

// A random blade-like shell: one NACA blade of random size, camber, thickness, twist, lean and
// sweep, as a mesh cloud (triangles split to about chord / 12).
fg::PointCloud random_shell(std::mt19937_64& g) {
  auto u = [&](double a, double b) { return a + (b - a) * fg::uniform01(g()); };
  fg::BladeSceneOptions so;
  so.blade.chord = u(0.03, 0.12);
  so.blade.chord_tip = so.blade.chord * u(0.5, 1.2);
  so.blade.span = u(0.05, 0.25);
  so.blade.camber = u(0.0, 0.08);
  so.blade.camber_pos = u(0.3, 0.6);
  so.blade.thickness = u(0.04, 0.15);
  so.blade.twist_hub = u(-0.3, 0.3);
  so.blade.twist_tip = so.blade.twist_hub + u(-0.9, 0.9);
  so.blade.lean = u(-0.3, 0.3);
  so.blade.sweep = u(-0.3, 0.3);
  so.blade.chord_points = 16;
  so.blade.span_stations = 8;
  so.rpy = Eigen::Vector3d(u(-3, 3), u(-1.5, 1.5), u(-3, 3));
  fg::MeshCloudOptions mo;
  mo.max_edge = so.blade.chord / 12;
  return fg::mesh_cloud(fg::make_blade_scene(so), mo).cloud;
}

void random_shells(int count) {
  std::mt19937_64 g(14);
  Counts n;
  for (int s = 0; s < count; ++s) {
    const fg::PointCloud c = random_shell(g);
    const int K = 2 + static_cast<int>(g() % 7);  // 2..8
    check_cloud(c, K, "shell " + std::to_string(s) + " K " + std::to_string(K), n);
  }
  EXPECT_GT(n.compared, 3 * count);
}

// Every bundled single blade as a mesh cloud with triangles split to max_edge, K = 2, 4, 6, 8.
void bundled_blades(double max_edge) {
  Counts n;
  for (const std::string b : {"rotor37_blade", "rotor67_blade", "naca2410_blade", "naca4412_twisted_blade"}) {
    fg::MeshCloudOptions mo;
    mo.max_edge = max_edge;
    const fg::PointCloud c = fg::mesh_cloud(fg::load_mesh(testdata(b + ".stl")), mo).cloud;
    for (int K : {2, 4, 6, 8})
      check_cloud(c, K, b + " max_edge " + std::to_string(max_edge) + " K " + std::to_string(K), n);
  }
  EXPECT_EQ(n.compared, 3 * (2 + 4 + 6 + 8) * 4);
}

// The default suite: the meshes' own vertices (no splitting) and 6 shells, about 25 s.
TEST(OptimalDominates, EveryClusterOfEveryBundledBlade) { bundled_blades(0.0); }
TEST(OptimalDominates, RandomBladeShells) { random_shells(6); }

// The 100 shells, and the regression gate's 4 mm and the main job's 2 mm clouds:
// `ctest -L long` in a build configured with -DFG_LONG_TESTS=ON (about 2 and 3 minutes).
TEST(OptimalDominates, DISABLED_RandomBladeShells100) { random_shells(100); }
TEST(OptimalDominates, DISABLED_BundledBladesSplitClouds) {
  bundled_blades(0.004);
  bundled_blades(0.002);
}

// Lloyd on volume (fit_envelope's refine): never larger than the unrefined optimal fit, every
// point and every triangle inside its (refined) owner, deterministic across thread counts.
TEST(RefinePartition, NeverLargerAndEveryTriangleInsideItsOwner) {
  std::mt19937_64 g(7);
  long gained = 0;
  for (int s = 0; s < 4; ++s) {
    const fg::PointCloud c = random_shell(g);
    fg::KMeansOptions ko;
    ko.k = 5, ko.alpha = 0.0;
    const auto km = fg::normal_kmeans(c.points, c.normals, ko);
    fg::FitEnvelopeOptions fo;
    fo.faces = &c.faces;
    fo.fit.evaluations = 30;
    const auto plain = fg::fit_envelope(c.points, c.normals, km.labels, fo);
    fo.refine = 8;
    const auto ref = fg::fit_envelope(c.points, c.normals, km.labels, fo);
    fo.parallel = false;
    const auto serial = fg::fit_envelope(c.points, c.normals, km.labels, fo);
    ASSERT_EQ(ref.status, fg::FitEnvelopeResult::Status::ok);
    EXPECT_NEAR(ref.unrefined_volume, plain.total_volume,
                1e-8 * plain.total_volume);  // before the final margin
    EXPECT_LE(ref.total_volume, plain.total_volume * (1 + kRel)) << "shell " << s;
    gained += ref.total_volume < plain.total_volume * (1 - 1e-3);
    EXPECT_EQ(ref.total_volume, serial.total_volume);
    // Independent check: every triangle has all three vertices inside SOME super-ellipsoid and
    // every point too (the refined owners are not the labels, so test the union).
    long out = 0;
    for (const auto& f : c.faces) {
      bool in = false;
      for (const auto& se : ref.superellipsoids) {
        bool all = true;
        for (int v : f) all = all && se.level(c.points[v]) <= 1.0 - 1e-9;
        in = in || all;
      }
      out += !in;
    }
    EXPECT_EQ(out, 0) << "shell " << s;
    EXPECT_LE(ref.max_level, 1.0 - 1e-9);
  }
  EXPECT_GE(gained, 1);  // it does something on these shells
}

// Triangles of c whose three vertices are in no single super-ellipsoid of env.
long faces_outside(const fg::PointCloud& c, const std::vector<fg::SuperEllipsoid>& env) {
  long out = 0;
  for (const auto& f : c.faces) {
    bool in = false;
    for (const auto& se : env) {
      bool all = true;
      for (int v : f) all = all && se.level(c.points[v]) <= 1.0 - 1e-9;
      in = in || all;
    }
    out += !in;
  }
  return out;
}

// A refinement move after the Lloyd rounds on `shells` random shells at K = k (enable turns it
// on; taken reads how many were taken): never larger than the Lloyd rounds alone (a move is taken
// only when it lowers the total, and the first phase is the same), K kept, every triangle still
// inside one super-ellipsoid, serial and parallel the same bits. Returns the moves taken.
int check_move_on_shells(std::uint64_t seed, int shells, int k, void (*enable)(fg::FitEnvelopeOptions&),
                         int (*taken)(const fg::FitEnvelopeResult&)) {
  std::mt19937_64 g(seed);
  int total = 0;
  for (int s = 0; s < shells; ++s) {
    const fg::PointCloud c = random_shell(g);
    fg::KMeansOptions ko;
    ko.k = k, ko.alpha = 0.0;
    const auto km = fg::normal_kmeans(c.points, c.normals, ko);
    fg::FitEnvelopeOptions fo;
    fo.faces = &c.faces;
    fo.fit.evaluations = 30;
    fo.refine = 8;
    const auto lloyd = fg::fit_envelope(c.points, c.normals, km.labels, fo);
    enable(fo);
    const auto mv = fg::fit_envelope(c.points, c.normals, km.labels, fo);
    fo.parallel = false;
    const auto serial = fg::fit_envelope(c.points, c.normals, km.labels, fo);
    EXPECT_EQ(mv.status, fg::FitEnvelopeResult::Status::ok);
    EXPECT_LE(mv.total_volume, lloyd.total_volume * (1 + kRel)) << "shell " << s;
    EXPECT_EQ(mv.total_volume, serial.total_volume);
    EXPECT_EQ(taken(mv), taken(serial));
    EXPECT_EQ(mv.superellipsoids.size(), lloyd.superellipsoids.size());  // K kept
    EXPECT_EQ(faces_outside(c, mv.superellipsoids), 0) << "shell " << s;
    std::printf("shell %d: Lloyd %g, with the move %g m^3 (%d taken)\n", s, lloyd.total_volume, mv.total_volume,
                taken(mv));
    total += taken(mv);
  }
  return total;
}

// Merge-split moves (FitEnvelopeOptions::merge_split): the checks above (none is taken on these
// shells: see the L scene below for one that must be).
TEST(RefinePartition, MergeSplitNeverLargerAndEveryTriangleInside) {
  check_move_on_shells(11, 4, 6, [](fg::FitEnvelopeOptions& o) { o.merge_split = 2; },
                       [](const fg::FitEnvelopeResult& r) { return r.merge_splits; });
}

// Boundary shifts (FitEnvelopeOptions::shift): the checks above, and at least one shift taken on
// these shells (the neighbour must grow, which Lloyd cannot do).
TEST(RefinePartition, ShiftNeverLargerAndEveryTriangleInside) {
  EXPECT_GE(check_move_on_shells(5, 3, 5, [](fg::FitEnvelopeOptions& o) { o.shift = 2; },
                                 [](const fg::FitEnvelopeResult& r) { return r.shifts; }),
            1);
}

// A scene built for the move: a square plate cut into two clusters (merging them costs almost
// nothing) and an L of two thin strips in one cluster (one super-ellipsoid around an L is large;
// split at the median along its principal axis, each arm gets a thin one). The move must be
// taken, lower the total, keep every point inside, and give the same bits serially.
TEST(RefinePartition, MergeSplitTakesTheMoveOnAnLAndASplitPlate) {
  std::vector<Eigen::Vector3d> P, N;
  std::vector<int> L;
  auto add = [&](double x, double y, int label) {
    for (double z : {-0.001, 0.001}) P.emplace_back(x, y, z), N.emplace_back(0, 0, 1), L.push_back(label);
  };
  for (int i = 0; i <= 20; ++i)
    for (int j = 0; j <= 20; ++j) add(0.3 + 0.005 * i, 0.005 * j, i < 10 ? 0 : 1);
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 2; ++j) {
      add(0.005 * i, 0.005 * j, 2);         // the arm along x
      if (i > 2) add(0.005 * j, 0.005 * i, 2);  // the arm along y
    }
  fg::FitEnvelopeOptions fo;
  fo.fit.evaluations = 30;
  fo.refine = 4;
  const auto lloyd = fg::fit_envelope(P, N, L, fo);
  fo.merge_split = 1;
  const auto ms = fg::fit_envelope(P, N, L, fo);
  fo.parallel = false;
  const auto serial = fg::fit_envelope(P, N, L, fo);
  ASSERT_EQ(ms.status, fg::FitEnvelopeResult::Status::ok);
  EXPECT_EQ(ms.merge_splits, 1);
  EXPECT_LT(ms.total_volume, 0.5 * lloyd.total_volume);
  EXPECT_EQ(ms.total_volume, serial.total_volume);
  ASSERT_EQ(ms.superellipsoids.size(), 3u);
  long out = 0;
  for (const auto& p : P) {
    bool in = false;
    for (const auto& se : ms.superellipsoids) in = in || se.level(p) <= 1.0 - 1e-9;
    out += !in;
  }
  EXPECT_EQ(out, 0);
  std::printf("L scene: Lloyd alone %g m^3, with the move %g m^3\n", lloyd.total_volume, ms.total_volume);
}

}  // namespace

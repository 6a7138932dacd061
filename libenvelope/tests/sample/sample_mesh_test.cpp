#include "envelope/sample/sample_mesh.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <random>
#include <sstream>

#include "envelope/core/blade_scene.hpp"
#include "envelope/core/mesh.hpp"
#include "geometry/random_stream.hpp"
#include "envelope/sample/sample_surface.hpp"
#include "geometry/closest_points.hpp"
#include "formats/io.hpp"
#include "formats/ply.hpp"

namespace {

std::string data(const std::string& rel) { return std::string(FG_SOURCE_DIR) + "/testdata/" + rel; }


// Brute force: distance to the mesh and the triangle that attains it.
std::pair<double, std::size_t> mesh_distance(const fg::TriangleMesh& m, const Eigen::Vector3d& p) {
  double best = 1e300;
  std::size_t bt = 0;
  for (std::size_t t = 0; t < m.num_triangles(); ++t) {
    const auto& f = m.triangles[t];
    const double d = (fg::closest_point_on_triangle(p, m.vertices[f[0]], m.vertices[f[1]], m.vertices[f[2]]) - p).squaredNorm();
    if (d < best) {
      best = d;
      bt = t;
    }
  }
  return {std::sqrt(best), bt};
}

// Inside test by ray parity (Moller-Trumbore) along a fixed oblique direction.
bool inside(const fg::TriangleMesh& m, const Eigen::Vector3d& p) {
  const Eigen::Vector3d dir = Eigen::Vector3d(0.5377, 0.8622, -0.3133).normalized();
  int hits = 0;
  for (const auto& f : m.triangles) {
    const Eigen::Vector3d &a = m.vertices[f[0]], &b = m.vertices[f[1]], &c = m.vertices[f[2]];
    const Eigen::Vector3d e1 = b - a, e2 = c - a, h = dir.cross(e2);
    const double det = e1.dot(h);
    if (std::abs(det) < 1e-300) continue;
    const Eigen::Vector3d s = p - a;
    const double u = s.dot(h) / det;
    if (u < 0 || u > 1) continue;
    const Eigen::Vector3d q = s.cross(e1);
    const double v = dir.dot(q) / det;
    if (v < 0 || u + v > 1) continue;
    if (e2.dot(q) / det > 0) ++hits;
  }
  return hits % 2 == 1;
}

// Uniform random point on the mesh by an independent method (rejection in the unit square).
Eigen::Vector3d oracle_point(const fg::TriangleMesh& m, std::mt19937_64& rng, std::size_t& tri) {
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> cum;
  double acc = 0;
  for (std::size_t t = 0; t < m.num_triangles(); ++t) cum.push_back(acc += m.area(t));
  tri = std::lower_bound(cum.begin(), cum.end(), u(rng) * acc) - cum.begin();
  double s = u(rng), t = u(rng);
  if (s + t > 1) {
    s = 1 - s;
    t = 1 - t;
  }
  const auto& f = m.triangles[tri];
  return m.vertices[f[0]] + s * (m.vertices[f[1]] - m.vertices[f[0]]) + t * (m.vertices[f[2]] - m.vertices[f[0]]);
}

fg::TriangleMesh small_blade() {
  fg::BladeSceneOptions o;
  o.blade.chord_points = 12;
  o.blade.span_stations = 6;
  o.blade.twist_tip = 0.4;
  return fg::make_blade_scene(o);
}

std::string ply_bytes(const fg::PointCloud& c) {
  std::ostringstream s;
  fg::write_ply(s, c);
  return s.str();
}

TEST(TriangleCoverRadius, BoundsNearestCornerDistanceByBruteForce) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Vector3d a(g(rng), g(rng), g(rng)), b(g(rng), g(rng), g(rng)), c(g(rng), g(rng), g(rng));
    const double r = fg::triangle_cover_radius(a, b, c);
    double worst = 0;
    const int n = 60;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        const Eigen::Vector3d p = a + (b - a) * (double(i) / n) + (c - a) * (double(j) / n);
        worst = std::max(worst, std::min({(p - a).norm(), (p - b).norm(), (p - c).norm()}));
      }
    EXPECT_LE(worst, r * (1 + 1e-12)) << trial;
    // The bound is the smallest enclosing circle: every corner is within r of its centre, and
    // r is at least half the longest edge.
    const double longest = std::max({(a - b).norm(), (b - c).norm(), (c - a).norm()});
    EXPECT_GE(r, 0.5 * longest * (1 - 1e-12));
  }
}

TEST(Cover, EveryMeshPointIsWithinRadiusOfASampleWithItsNormal) {
  for (const std::string which : {"blade", "rotor37"}) {
    fg::TriangleMesh m;
    fg::SampleOptions opt;
    if (which == "blade") {
      m = small_blade();
      opt.cover_spacing = 0.004;
    } else {
      if (!std::filesystem::exists(data("rotor37_blade.stl"))) GTEST_SKIP();
      m = fg::load_mesh(data("rotor37_blade.stl"));
      opt.cover_spacing = 0.002;
    }
    const fg::SampleResult res = fg::sample_mesh(m, opt);
    ASSERT_GT(res.cover_radius, 0);
    // Group samples by exact normal: the face normal of the triangle a mesh point lies on.
    std::map<std::array<double, 3>, std::vector<Eigen::Vector3d>> by_normal;
    for (std::size_t i = 0; i < res.cloud.size(); ++i) {
      const auto& n = res.cloud.normals[i];
      by_normal[{n.x(), n.y(), n.z()}].push_back(res.cloud.points[i]);
      EXPECT_NEAR(n.norm(), 1.0, 1e-12);
    }
    std::mt19937_64 rng(5);
    double worst = 0;
    for (int k = 0; k < 20000; ++k) {
      std::size_t t;
      const Eigen::Vector3d p = oracle_point(m, rng, t);
      const Eigen::Vector3d n = m.normal(t);
      const auto it = by_normal.find({n.x(), n.y(), n.z()});
      ASSERT_NE(it, by_normal.end()) << "no sample carries triangle " << t << "'s normal";
      double best = 1e300;
      for (const auto& q : it->second) best = std::min(best, (q - p).norm());
      worst = std::max(worst, best);
      ASSERT_LE(best, res.cover_radius) << which << " point " << k << " triangle " << t;
    }
    // Not vacuous: the radius is attained to within a factor of two.
    EXPECT_GT(worst, 0.5 * res.cover_radius) << which;
    EXPECT_NE(std::find(res.cloud.comments.begin(), res.cloud.comments.end(),
                        "fghocbf cover_radius " + fg::format_double(res.cover_radius)),
              res.cloud.comments.end());
  }
}

TEST(Cover, SharedCornersAppearOncePerDistinctNormal) {
  // A box: each corner touches 3 faces; both triangles of a face have bit-identical normals.
  fg::TriangleMesh m;
  for (int i = 0; i < 8; ++i) m.vertices.emplace_back(i & 1, i & 2 ? 1 : 0, i & 4 ? 1 : 0);
  const int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : q) {
    m.triangles.emplace_back(f[0], f[1], f[2]);
    m.triangles.emplace_back(f[0], f[2], f[3]);
  }
  fg::SampleOptions opt;
  opt.cover_spacing = 0.25;
  const auto res = fg::sample_mesh(m, opt);
  for (const auto& v : m.vertices) {
    int count = 0;
    for (const auto& p : res.cloud.points) count += p == v;
    EXPECT_EQ(count, 3);
  }
  EXPECT_EQ(res.cloud.size(), 6u * 49u);  // m = ceil(sqrt(2) / 0.25) = 6: 7 x 7 per face
  for (std::size_t i = 0; i < res.cloud.size(); ++i)
    EXPECT_GT(res.cloud.normals[i].dot(res.cloud.points[i] - Eigen::Vector3d(0.5, 0.5, 0.5)), 0);
}

TEST(Uniform, ExactCountOnSurfaceOutwardAndAreaWeighted) {
  const fg::TriangleMesh m = small_blade();
  fg::SampleOptions opt;
  opt.mode = fg::SampleMode::uniform;
  opt.points = 3000;
  opt.seed = 9;
  const auto res = fg::sample_mesh(m, opt);
  ASSERT_EQ(res.cloud.size(), 3000u);
  std::vector<double> hits(m.num_triangles(), 0);
  for (std::size_t i = 0; i < res.cloud.size(); ++i) {
    const auto [d, t] = mesh_distance(m, res.cloud.points[i]);
    EXPECT_LT(d, 1e-12);
    EXPECT_NEAR(res.cloud.normals[i].norm(), 1.0, 1e-12);
    EXPECT_GT(res.cloud.normals[i].dot(m.normal(t)), 0.999);
    EXPECT_FALSE(inside(m, res.cloud.points[i] + 1e-4 * res.cloud.normals[i])) << i;
    hits[t] += 1;
  }
  // Chi-square over the caps vs the sides: two bins, expected by area.
  double cap_area = 0, cap_hits = 0;
  for (std::size_t t = 0; t < m.num_triangles(); ++t)
    if (std::abs(m.normal(t).z()) > 0.999) {
      cap_area += m.area(t);
      cap_hits += hits[t];
    }
  const double p = cap_area / m.total_area();
  const double sd = std::sqrt(3000 * p * (1 - p));
  EXPECT_NEAR(cap_hits, 3000 * p, 4 * sd);
}

TEST(Uniform, DeterministicAndIndependentOfThreadCount) {
  const fg::TriangleMesh m = small_blade();
  fg::SampleOptions opt;
  opt.mode = fg::SampleMode::uniform;
  opt.points = 200000;  // several chunks
  const std::string a = ply_bytes(fg::sample_mesh(m, opt).cloud);
  std::string b;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    b = ply_bytes(fg::sample_mesh(m, opt).cloud);
  }
  EXPECT_EQ(a, b);
  opt.seed = 2;
  EXPECT_NE(a, ply_bytes(fg::sample_mesh(m, opt).cloud));
}

// The sampler's contract written out plainly: stream c of RandomStream(seed, c) serves points
// [c * 65536, (c + 1) * 65536); per point one number picks the triangle by a full binary search
// on the cumulative area, two more warp the barycentrics. The sampler's guide table and
// prefetching batches must give the same bits, across a chunk boundary.
TEST(Uniform, BitIdenticalToAPlainSequentialReimplementation) {
  const fg::TriangleMesh mesh = fg::load_mesh(data("naca2410_blade.stl"));  // closed, outward
  fg::SampleOptions o;
  o.mode = fg::SampleMode::uniform;
  o.points = 70000;
  o.seed = 11;
  const fg::PointCloud got = fg::sample_mesh(mesh, o).cloud;
  std::vector<double> cum;
  double acc = 0.0;
  for (std::size_t t = 0; t < mesh.num_triangles(); ++t) {
    if (mesh.normal(t).squaredNorm() > 0.0) acc += mesh.area(t);
    cum.push_back(acc);
  }
  std::size_t mismatches = 0;
  for (std::size_t c = 0; c * 65536 < o.points; ++c) {
    fg::RandomStream rng(o.seed, c);
    for (std::size_t i = c * 65536; i < std::min(o.points, (c + 1) * 65536); ++i) {
      const double x = rng.uniform() * acc;
      auto it = std::upper_bound(cum.begin(), cum.end(), x);
      if (it == cum.end()) --it;
      const auto t = static_cast<std::size_t>(it - cum.begin());
      const double r1 = std::sqrt(rng.uniform()), u2 = rng.uniform();
      const double w1 = r1 * (1.0 - u2), w2 = r1 * u2, w0 = 1.0 - w1 - w2;
      const Eigen::Vector3i& f = mesh.triangles[t];
      const Eigen::Vector3d p = w0 * mesh.vertices[f[0]] + w1 * mesh.vertices[f[1]] + w2 * mesh.vertices[f[2]];
      mismatches += !(p == got.points[i] && mesh.normal(t) == got.normals[i]);
    }
  }
  EXPECT_EQ(mismatches, 0u);
}

TEST(Uniform, FlippedTrianglesStillGiveOutwardNormals) {
  fg::TriangleMesh m = small_blade();
  std::mt19937_64 rng(1);
  for (auto& t : m.triangles)
    if (rng() % 3 == 0) std::swap(t[1], t[2]);
  fg::SampleOptions opt;
  opt.mode = fg::SampleMode::uniform;
  opt.points = 2000;
  const auto res = fg::sample_mesh(m, opt);
  EXPECT_GT(res.triangles_flipped, 0u);
  for (std::size_t i = 0; i < res.cloud.size(); ++i)
    EXPECT_FALSE(inside(m, res.cloud.points[i] + 1e-4 * res.cloud.normals[i])) << i;
}

TEST(Uniform, SmoothNormalsAreCloserToTheSphere) {
  // Octahedron subdivided and pushed to the unit sphere.
  fg::TriangleMesh m;
  const int n = 8;
  const Eigen::Vector3d ax[3] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};
  std::map<std::array<double, 3>, int> idx;
  auto vid = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = p.normalized();
    auto [it, ins] = idx.emplace(std::array<double, 3>{q.x(), q.y(), q.z()}, int(m.vertices.size()));
    if (ins) m.vertices.push_back(q);
    return it->second;
  };
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      for (int sz : {-1, 1}) {
        Eigen::Vector3d a = sx * ax[0], b = sy * ax[1], c = sz * ax[2];
        if (sx * sy * sz < 0) std::swap(b, c);
        for (int i = 0; i < n; ++i)
          for (int j = 0; i + j < n; ++j) {
            auto P = [&](int u, int v) { return Eigen::Vector3d(a + (b - a) * u / double(n) + (c - a) * v / double(n)); };
            m.triangles.emplace_back(vid(P(i, j)), vid(P(i + 1, j)), vid(P(i, j + 1)));
            if (i + j + 1 < n) m.triangles.emplace_back(vid(P(i + 1, j)), vid(P(i + 1, j + 1)), vid(P(i, j + 1)));
          }
      }
  ASSERT_TRUE(fg::mesh_topology(m).oriented());
  fg::SampleOptions opt;
  opt.mode = fg::SampleMode::uniform;
  opt.points = 5000;
  const auto flat = fg::sample_mesh(m, opt);
  opt.smooth_normals = true;
  const auto smooth = fg::sample_mesh(m, opt);
  double ef = 0, es = 0;
  for (std::size_t i = 0; i < 5000; ++i) {
    ef += std::acos(std::min(1.0, flat.cloud.normals[i].dot(flat.cloud.points[i].normalized())));
    es += std::acos(std::min(1.0, smooth.cloud.normals[i].dot(smooth.cloud.points[i].normalized())));
    EXPECT_NEAR(smooth.cloud.normals[i].norm(), 1.0, 1e-12);
  }
  EXPECT_LT(es, 0.5 * ef);
}

TEST(BlueNoise, MinimumSpacingHoldsAndSurfaceIsSaturated) {
  const fg::TriangleMesh m = small_blade();
  fg::SampleOptions opt;
  opt.mode = fg::SampleMode::blue_noise;
  opt.spacing = 0.005;
  const auto res = fg::sample_mesh(m, opt);
  const auto& P = res.cloud.points;
  ASSERT_GT(P.size(), 100u);
  double dmin = 1e300;
  for (std::size_t i = 0; i < P.size(); ++i)
    for (std::size_t j = i + 1; j < P.size(); ++j) dmin = std::min(dmin, (P[i] - P[j]).norm());
  EXPECT_GE(dmin, opt.spacing);
  std::mt19937_64 rng(2);
  int covered = 0;
  const int trials = 2000;
  for (int k = 0; k < trials; ++k) {
    std::size_t t;
    const Eigen::Vector3d p = oracle_point(m, rng, t);
    double best = 1e300;
    for (const auto& q : P) best = std::min(best, (q - p).norm());
    covered += best <= opt.spacing;
  }
  EXPECT_GT(covered, 0.98 * trials);
  EXPECT_EQ(ply_bytes(res.cloud), ply_bytes(fg::sample_mesh(m, opt).cloud));
}

TEST(SampleMesh, RejectsBadOptions) {
  const fg::TriangleMesh m = small_blade();
  fg::SampleOptions o;
  o.mode = fg::SampleMode::uniform;
  EXPECT_THROW(fg::sample_mesh(m, o), std::invalid_argument);  // points = 0
  o.mode = fg::SampleMode::blue_noise;
  o.spacing = -1;
  EXPECT_THROW(fg::sample_mesh(m, o), std::invalid_argument);
  o.spacing = std::nan("");
  EXPECT_THROW(fg::sample_mesh(m, o), std::invalid_argument);
  EXPECT_THROW(fg::sample_mesh(fg::TriangleMesh{}, fg::SampleOptions{}), std::invalid_argument);
}

// 5,000 points on rotor37, on the surface with outward normals, by the same call fg-sample makes.
TEST(SampleSurface, Rotor37FiveThousandPointsOnSurfaceAndOutward) {
  if (!std::filesystem::exists(data("rotor37_blade.stl"))) GTEST_SKIP();
  fg::SurfaceSampleOptions opt;
  opt.sample.mode = fg::SampleMode::uniform;
  opt.sample.points = 5000;
  opt.sample.seed = 1;
  const auto res = fg::sample_surface(data("rotor37_blade.stl"), opt);
  const fg::TriangleMesh m = fg::load_mesh(data("rotor37_blade.stl"));
  ASSERT_EQ(res.cloud.size(), 5000u);
  // Round trip through the PLY bytes the tool writes.
  std::istringstream in(ply_bytes(res.cloud));
  const fg::PointCloud c = fg::read_ply(in, "mem.ply");
  int outside_in = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_LT(mesh_distance(m, c.points[i]).first, 1e-6) << i;
    EXPECT_NEAR(c.normals[i].norm(), 1.0, 1e-9);
    EXPECT_FALSE(inside(m, c.points[i] + 1e-4 * c.normals[i])) << i;
    outside_in += !inside(m, c.points[i] - 1e-4 * c.normals[i]);
  }
  EXPECT_LT(outside_in, 250);  // inward offsets land inside except at the thin edges
}

}  // namespace

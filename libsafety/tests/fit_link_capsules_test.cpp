// fit_link_capsules.hpp: the certificate (every corner of every triangle inside its capsule by
// the allowance, checked here with the test's own distance) on seeded random meshes, the grid
// of the numbers, the volume against a known capsule, the union volume against closed forms,
// and the argument checks.
#include "safety/fit_link_capsules.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <random>

namespace {

// The test's own distance: nearest point of the segment by projection, clamped.
double dist(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double t = d.squaredNorm() > 0 ? std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

struct Mesh {
  std::vector<Eigen::Vector3d> v;
  std::vector<std::array<int, 3>> t;
};

// Points on the surface of a random bent tube (two or three straight pieces, random radii),
// triangles from consecutive points along it.
Mesh random_tube(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-1.0, 1.0), R(0.02, 0.06), L(0.05, 0.2);
  std::uniform_int_distribution<int> pieces(1, 3);
  Mesh m;
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  const int n = pieces(rng);
  for (int p = 0; p < n; ++p) {
    Eigen::Vector3d u(U(rng), U(rng), U(rng));
    u.normalize();
    const Eigen::Vector3d e1 = u.unitOrthogonal(), e2 = u.cross(e1);
    const double len = L(rng), r = R(rng);
    for (int i = 0; i < 150; ++i) {
      const double s = (U(rng) + 1) / 2 * len, phi = M_PI * U(rng);
      m.v.push_back(start + s * u + r * (std::cos(phi) * e1 + std::sin(phi) * e2));
    }
    start += len * u;
  }
  std::vector<int> order(m.v.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  for (std::size_t i = 0; i + 2 < order.size(); ++i) m.t.push_back({order[i], order[i + 1], order[i + 2]});
  return m;
}

TEST(FitLinkCapsules, EveryTriangleInsideItsCapsuleOnRandomTubes) {
  std::mt19937_64 rng(11);
  int cases = 0;
  for (int c = 0; c < 4; ++c) {
    const Mesh m = random_tube(rng);
    for (int k = 1; k <= 3; ++k) {
      fg::CapsuleFitOptions opt;
      opt.capsules = k;
      opt.allowance = 2e-4;
      const fg::CapsuleFitResult r = fg::fit_link_capsules(m.v, m.t, opt);
      ASSERT_EQ(static_cast<int>(r.capsules.size()), k);
      ASSERT_EQ(r.triangle_capsule.size(), m.t.size());
      for (std::size_t t = 0; t < m.t.size(); ++t) {
        const int ci = r.triangle_capsule[t];
        ASSERT_GE(ci, 0);
        ASSERT_LT(ci, k);
        const fg::LinkCapsule& cap = r.capsules[ci];
        for (int v : m.t[t]) EXPECT_LE(dist(m.v[v], cap.a, cap.b) + opt.allowance, cap.radius);
      }
      for (const fg::LinkCapsule& cap : r.capsules) {  // multiples of the grid
        EXPECT_NEAR(cap.radius / opt.grid, std::round(cap.radius / opt.grid), 1e-6);
        for (int i = 0; i < 3; ++i) {
          EXPECT_NEAR(cap.a[i] / opt.grid, std::round(cap.a[i] / opt.grid), 1e-6);
          EXPECT_NEAR(cap.b[i] / opt.grid, std::round(cap.b[i] / opt.grid), 1e-6);
        }
      }
      ++cases;
    }
  }
  EXPECT_EQ(cases, 12);
}

TEST(FitLinkCapsules, OneCapsuleRecoversAKnownCapsule) {
  // Points on the surface of a capsule (cylinder and both caps): the smallest capsule holding
  // them is that capsule, up to the allowance and the grid.
  std::mt19937_64 rng(4);
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const Eigen::Vector3d a(0.01, -0.02, 0.03), b(0.05, 0.1, -0.04);
  const double r = 0.045;
  const Eigen::Vector3d u = (b - a).normalized();
  Mesh m;
  for (int i = 0; i < 3000; ++i) {
    Eigen::Vector3d d(N(rng), N(rng), N(rng));
    d.normalize();
    const double s = U(rng);
    Eigen::Vector3d p;
    if (i % 3 == 0) p = (d.dot(u) < 0 ? a : b) + r * d;                 // the caps
    else p = a + s * (b - a) + r * (d - d.dot(u) * u).normalized();  // the cylinder
    m.v.push_back(p);
  }
  for (std::size_t i = 0; i + 2 < m.v.size(); i += 3)
    m.t.push_back({static_cast<int>(i), static_cast<int>(i + 1), static_cast<int>(i + 2)});
  const fg::CapsuleFitResult res = fg::fit_link_capsules(m.v, m.t);
  const double truth = M_PI * r * r * (b - a).norm() + 4.0 / 3.0 * M_PI * r * r * r;
  std::printf("known capsule %.4e m^3, fitted %.4e m^3 (r %.4f)\n", truth, res.volume_sum, res.capsules[0].radius);
  EXPECT_LT(res.volume_sum, truth * 1.02);
  EXPECT_GT(res.volume_sum, truth * 0.98);
}

TEST(FitLinkCapsules, UnionVolumeMatchesClosedForms) {
  const fg::LinkCapsule c1{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.1, 0, 0), 0.03};
  const fg::LinkCapsule c2{Eigen::Vector3d(0, 0.2, 0), Eigen::Vector3d(0, 0.2, 0), 0.02};  // a ball
  const double v1 = M_PI * 0.03 * 0.03 * 0.1 + 4.0 / 3.0 * M_PI * std::pow(0.03, 3);
  const double v2 = 4.0 / 3.0 * M_PI * std::pow(0.02, 3);
  EXPECT_DOUBLE_EQ(fg::capsule_volume(c1), v1);
  EXPECT_NEAR(fg::capsule_union_volume({c1}, 5e-4), v1, 0.01 * v1);
  EXPECT_NEAR(fg::capsule_union_volume({c1, c2}, 5e-4), v1 + v2, 0.01 * (v1 + v2));
  EXPECT_NEAR(fg::capsule_union_volume({c1, c1}, 5e-4), v1, 0.01 * v1);  // overlap counted once
  EXPECT_THROW(fg::capsule_union_volume({c1}, 0.0), std::invalid_argument);
}

TEST(FitLinkCapsules, BadArguments) {
  const std::vector<Eigen::Vector3d> v = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const std::vector<std::array<int, 3>> t = {{0, 1, 2}};
  fg::CapsuleFitOptions opt;
  EXPECT_THROW(fg::fit_link_capsules({}, t, opt), std::invalid_argument);
  EXPECT_THROW(fg::fit_link_capsules(v, {{0, 1, 3}}, opt), std::invalid_argument);
  EXPECT_THROW(fg::fit_link_capsules({{0, 0, 0}, {1, 0, 0}, {0, std::nan(""), 0}}, t, opt), std::invalid_argument);
  opt.capsules = 2;  // more capsules than triangles
  EXPECT_THROW(fg::fit_link_capsules(v, t, opt), std::invalid_argument);
  opt.capsules = 0;
  EXPECT_THROW(fg::fit_link_capsules(v, t, opt), std::invalid_argument);
  opt = {};
  opt.allowance = -1e-3;
  EXPECT_THROW(fg::fit_link_capsules(v, t, opt), std::invalid_argument);
  opt = {};
  opt.grid = 0.0;
  EXPECT_THROW(fg::fit_link_capsules(v, t, opt), std::invalid_argument);
  opt = {};
  const fg::CapsuleFitResult r = fg::fit_link_capsules(v, t, opt);  // one triangle: fine
  for (const auto& p : v) EXPECT_LE(dist(p, r.capsules[0].a, r.capsules[0].b), r.capsules[0].radius);
}

}  // namespace

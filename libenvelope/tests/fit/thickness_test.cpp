#include "envelope/fit/thickness.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "synthetic_shell.hpp"

namespace {
using V = Eigen::Vector3d;

TEST(Thickness, TwoParallelFaces) {
  std::vector<V> P, N;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 20; ++j) {
      P.push_back(V(0.001 * i, 0.001 * j, 0.0025)), N.push_back(V(0, 0, 1));
      P.push_back(V(0.001 * i + 0.0005, 0.001 * j, -0.0025)), N.push_back(V(0, 0, -1));
    }
  const auto r = fg::measure_thickness(P, N);
  ASSERT_EQ(r.status, fg::ThicknessResult::Status::ok);
  EXPECT_NEAR(r.thickness, 0.005, 1e-12);
}

TEST(Thickness, OneFaceHasNoThickness) {
  std::vector<V> P, N;
  for (int i = 0; i < 30; ++i) P.push_back(V(0.01 * i, 0.003 * (i % 5), 0)), N.push_back(V(0, 0, 1));
  EXPECT_EQ(fg::measure_thickness(P, N).status, fg::ThicknessResult::Status::no_opposite_face);
  EXPECT_THROW(fg::measure_thickness({}, {}), std::invalid_argument);
}

TEST(Thickness, SyntheticShellWall) {
  const auto s = fgtest::make_shell();
  const auto r = fg::measure_thickness(s.points, s.normals);
  ASSERT_EQ(r.status, fg::ThicknessResult::Status::ok);
  EXPECT_NEAR(r.thickness, 0.003, 0.0005);
}
// The measurement by plain scans over all points (the implementation before the x-sorted
// pruning): the same thickness, hits and status bit for bit.
fg::ThicknessResult brute(const std::vector<V>& P, const std::vector<V>& N, const fg::ThicknessOptions& o = {}) {
  const std::size_t n = P.size(), probes = std::min<std::size_t>(n, static_cast<std::size_t>(o.max_probes)), stride = n / probes;
  double radius = o.ray_radius;
  if (!(radius > 0)) {
    std::vector<double> nn;
    for (std::size_t k = 0; k < probes; ++k) {
      const std::size_t i = k * stride;
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j < n; ++j)
        if (j != i && (P[j] - P[i]).squaredNorm() > 0) best = std::min(best, (P[j] - P[i]).squaredNorm());
      if (std::isfinite(best)) nn.push_back(std::sqrt(best));
    }
    std::nth_element(nn.begin(), nn.begin() + static_cast<long>(nn.size() / 2), nn.end());
    radius = 2 * nn[nn.size() / 2];
  }
  std::vector<double> depth;
  for (std::size_t k = 0; k < probes; ++k) {
    const std::size_t i = k * stride;
    const V d = -N[i];
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < n; ++j) {
      if (N[j].dot(N[i]) >= -0.5) continue;
      const V v = P[j] - P[i];
      const double along = v.dot(d);
      if (along > 0 && (v - along * d).squaredNorm() <= radius * radius) best = std::min(best, along);
    }
    if (std::isfinite(best)) depth.push_back(best);
  }
  fg::ThicknessResult r;
  r.hits = static_cast<int>(depth.size());
  if (depth.empty()) return r;
  std::nth_element(depth.begin(), depth.begin() + static_cast<long>(depth.size() / 2), depth.end());
  r.thickness = depth[depth.size() / 2];
  r.status = r.thickness > 0 ? fg::ThicknessResult::Status::ok : fg::ThicknessResult::Status::no_opposite_face;
  return r;
}

TEST(Thickness, IdenticalToTheBruteForceScan) {
  std::vector<std::pair<std::vector<V>, std::vector<V>>> clouds;
  const auto s = fgtest::make_shell(8, 9);
  clouds.push_back({s.points, s.normals});
  std::mt19937_64 g(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<V> P, N;  // a noisy slab with many equal x (a lattice in x) and random normals
  for (int i = 0; i < 3000; ++i) {
    P.push_back(V(0.001 * (i % 37), u(g) * 0.05, u(g) * 0.002));
    N.push_back(V(u(g), u(g), u(g) + (i % 2 ? 2 : -2)).normalized());
  }
  clouds.push_back({P, N});
  for (const auto& [cp, cn] : clouds)
    for (double rr : {0.0, 0.0005, 0.004}) {
      fg::ThicknessOptions o;
      o.ray_radius = rr;
      const auto a = fg::measure_thickness(cp, cn, o), b = brute(cp, cn, o);
      EXPECT_EQ(a.thickness, b.thickness);
      EXPECT_EQ(a.hits, b.hits);
      EXPECT_EQ(a.status, b.status);
      EXPECT_GT(b.hits, 0);
    }
}
}  // namespace

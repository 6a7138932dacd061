#include "envelope/kmeans.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

namespace {
using V = Eigen::Vector3d;

// Two thin plates (both faces each) with tilted normals: a cloud with structure.
void cloud(std::uint64_t seed, int n, std::vector<V>& P, std::vector<V>& N) {
  std::mt19937_64 g(seed);
  auto u = [&] { return fg::uniform01(g()) * 2.0 - 1.0; };
  P.clear(), N.clear();
  for (int i = 0; i < n; ++i) {
    const int part = i % 4;
    const double x = u(), y = u();
    const V base = part < 2 ? V(x, y, 0.0) : V(2.5 + x, y, 0.5 * x);
    V nrm = part < 2 ? V(0, 0, 1) : V(-0.5, 0, 1).normalized();
    if (part % 2) nrm = -nrm;
    P.push_back(base + 0.01 * nrm);
    N.push_back(nrm);
  }
}

// Brute-force eq. 5 from the returned centres: every label must be an argmin of D_il.
void expect_assignment_is_argmin(const std::vector<V>& P, const std::vector<V>& N, const fg::KMeansResult& r,
                                 double alpha, fg::NormalMode mode) {
  const std::size_t K = r.centers.size();
  double tmax = 0, dmax = 0;
  for (std::size_t i = 0; i < P.size(); ++i)
    for (std::size_t l = 0; l < K; ++l) {
      double c = N[i].dot(r.normals[l]);
      if (mode == fg::NormalMode::unoriented) c = std::fabs(c);
      tmax = std::max(tmax, std::acos(std::max(-1.0, std::min(1.0, c))));
      dmax = std::max(dmax, (P[i] - r.centers[l]).norm());
    }
  for (std::size_t i = 0; i < P.size(); ++i) {
    std::vector<double> D(K);
    for (std::size_t l = 0; l < K; ++l) {
      double c = N[i].dot(r.normals[l]);
      if (mode == fg::NormalMode::unoriented) c = std::fabs(c);
      const double th = std::acos(std::max(-1.0, std::min(1.0, c)));
      D[l] = (tmax > 0 ? alpha * th / tmax : 0) + (dmax > 0 ? (1 - alpha) * (P[i] - r.centers[l]).norm() / dmax : 0);
    }
    const double mine = D[r.labels[i]];
    for (std::size_t l = 0; l < K; ++l) ASSERT_LE(mine, D[l] + 1e-12) << "point " << i;
  }
}

TEST(NormalKMeans, ConvergedAssignmentIsEq5ArgminBruteForce) {
  for (auto mode : {fg::NormalMode::oriented, fg::NormalMode::unoriented})
    for (double alpha : {0.0, 0.3, 0.7, 1.0})
      for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        std::vector<V> P, N;
        cloud(seed, 800, P, N);
        fg::KMeansOptions o;
        o.k = 5, o.alpha = alpha, o.normals = mode, o.seed = seed;
        const fg::KMeansResult r = fg::normal_kmeans(P, N, o);
        // alpha = 1 with fewer distinct normals than K can only cycle through re-seeds.
        if (alpha == 1.0 && mode == fg::NormalMode::oriented) continue;
        ASSERT_EQ(r.status, fg::KMeansResult::Status::converged) << alpha << " " << seed;
        expect_assignment_is_argmin(P, N, r, alpha, mode);
      }
}

TEST(NormalKMeans, CentresAreEq6Means) {
  std::vector<V> P, N;
  cloud(3, 600, P, N);
  fg::KMeansOptions o;
  o.k = 4, o.alpha = 0.4, o.normals = fg::NormalMode::oriented;
  const fg::KMeansResult r = fg::normal_kmeans(P, N, o);
  for (int l = 0; l < 4; ++l) {
    V ps = V::Zero(), ns = V::Zero();
    long m = 0;
    for (std::size_t i = 0; i < P.size(); ++i)
      if (r.labels[i] == l) ps += P[i], ns += N[i], ++m;
    ASSERT_GT(m, 0);
    EXPECT_EQ(m, r.sizes[l]);
    EXPECT_LT((ps / m - r.centers[l]).norm(), 1e-12);
    if (ns.norm() > 1e-9) {
      EXPECT_LT((ns.normalized() - r.normals[l]).norm(), 1e-12);
    }
  }
}

TEST(NormalKMeans, UnorientedMeanNormalIsPrincipalAxis) {
  std::vector<V> P, N;
  cloud(4, 400, P, N);
  fg::KMeansOptions o;
  o.k = 2, o.alpha = 0.0, o.normals = fg::NormalMode::unoriented;
  const fg::KMeansResult r = fg::normal_kmeans(P, N, o);
  // The two plates are far apart: each cluster is one plate with both faces, normals +-n.
  for (int l = 0; l < 2; ++l) {
    // n_bar maximises sum (n . v)^2 over unit v: check against 2000 random directions.
    double best = 0, mine = 0;
    std::mt19937_64 g(7);
    for (int t = 0; t < 2000; ++t) {
      V v(fg::uniform01(g()) - 0.5, fg::uniform01(g()) - 0.5, fg::uniform01(g()) - 0.5);
      v.normalize();
      double s = 0;
      for (std::size_t i = 0; i < P.size(); ++i)
        if (r.labels[i] == l) s += std::pow(N[i].dot(v), 2);
      best = std::max(best, s);
    }
    for (std::size_t i = 0; i < P.size(); ++i)
      if (r.labels[i] == l) mine += std::pow(N[i].dot(r.normals[l]), 2);
    EXPECT_GE(mine, best * (1 - 1e-12));
  }
}

TEST(NormalKMeans, DeterministicForSeed) {
  std::vector<V> P, N;
  cloud(9, 1000, P, N);
  fg::KMeansOptions o;
  o.k = 6, o.alpha = 0.5, o.seed = 42;
  const auto a = fg::normal_kmeans(P, N, o), b = fg::normal_kmeans(P, N, o);
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_EQ(a.iterations, b.iterations);
}

TEST(NormalKMeans, SeparatesNormalsWhenAlphaIsOne) {
  // One plate, two faces 1 mm apart: alpha = 1 oriented splits by normal sign exactly.
  std::vector<V> P, N;
  std::mt19937_64 g(1);
  for (int i = 0; i < 500; ++i) {
    const V nrm = (i % 2) ? V(0, 0, 1) : V(0, 0, -1);
    P.push_back(V(fg::uniform01(g()), fg::uniform01(g()), 0) + 0.0005 * nrm);
    N.push_back(nrm);
  }
  fg::KMeansOptions o;
  o.k = 2, o.alpha = 1.0, o.normals = fg::NormalMode::oriented;
  const auto r = fg::normal_kmeans(P, N, o);
  for (int i = 2; i < 500; ++i) EXPECT_EQ(r.labels[i], r.labels[i % 2]);
  EXPECT_NE(r.labels[0], r.labels[1]);
}

TEST(NormalKMeans, NoEmptyClustersEvenWithDuplicates) {
  std::vector<V> P(20, V(1, 2, 3)), N(20, V(0, 0, 1));
  P[19] = V(2, 2, 3);
  fg::KMeansOptions o;
  o.k = 3;
  const auto r = fg::normal_kmeans(P, N, o);
  for (long s : r.sizes) EXPECT_GT(s, 0);
}

TEST(NormalKMeans, RejectsBadArguments) {
  std::vector<V> P(5, V::Zero()), N(5, V(0, 0, 1));
  fg::KMeansOptions o;
  o.k = 6;
  EXPECT_THROW(fg::normal_kmeans(P, N, o), std::invalid_argument);
  o.k = 2, o.alpha = 1.5;
  EXPECT_THROW(fg::normal_kmeans(P, N, o), std::invalid_argument);
  o.alpha = 0.5;
  EXPECT_THROW(fg::normal_kmeans({}, {}, o), std::invalid_argument);
  N.pop_back();
  EXPECT_THROW(fg::normal_kmeans(P, N, o), std::invalid_argument);
}

TEST(Uniform01, TopBitsInUnitInterval) {
  EXPECT_EQ(fg::uniform01(0), 0.0);
  EXPECT_LT(fg::uniform01(~0ULL), 1.0);
  EXPECT_EQ(fg::uniform01(1ULL << 63), 0.5);
}
}  // namespace

#include "envelope/fit/kmeans.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Eigenvalues>
#include <algorithm>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "synthetic_shell.hpp"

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

// The straightforward algorithm the header describes, every D_il computed with arccos (the
// implementation before the pruned evaluation): labels, centres and iteration counts must be
// identical bit for bit, so the pruning changes speed only.
fg::KMeansResult reference_kmeans(const std::vector<V>& P, const std::vector<V>& N, const fg::KMeansOptions& o) {
  const std::size_t n = P.size(), K = static_cast<std::size_t>(o.k);
  auto all_d = [&](const std::vector<V>& c, const std::vector<V>& nb, std::vector<double>& D) {
    const std::size_t L = c.size();
    std::vector<double> th(n * L), di(n * L);
    double tmax = 0, dmax = 0;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t l = 0; l < L; ++l) {
        th[i * L + l] = o.alpha > 0 ? fg::normal_angle(N[i], nb[l], o.normals) : 0.0;
        di[i * L + l] = (P[i] - c[l]).norm();
        tmax = std::max(tmax, th[i * L + l]), dmax = std::max(dmax, di[i * L + l]);
      }
    const double ta = tmax > 0 ? o.alpha / tmax : 0, da = dmax > 0 ? (1 - o.alpha) / dmax : 0;
    D.resize(n * L);
    for (std::size_t k = 0; k < n * L; ++k) D[k] = ta * th[k] + da * di[k];
  };
  std::mt19937_64 rng(o.seed);
  std::vector<V> c, nb;
  std::vector<char> chosen(n, 0);
  const std::size_t first = std::min(n - 1, static_cast<std::size_t>(fg::uniform01(rng()) * static_cast<double>(n)));
  c.push_back(P[first]), nb.push_back(N[first]), chosen[first] = 1;
  std::vector<double> D, best(n);
  while (c.size() < K) {
    all_d(c, nb, D);
    const std::size_t L = c.size();
    double total = 0;
    for (std::size_t i = 0; i < n; ++i) {
      double m = D[i * L];
      for (std::size_t l = 1; l < L; ++l) m = std::min(m, D[i * L + l]);
      best[i] = chosen[i] ? 0.0 : m * m;
      total += best[i];
    }
    std::size_t pick = n;
    if (total > 0) {
      const double target = fg::uniform01(rng()) * total;
      double acc = 0;
      for (std::size_t i = 0; i < n; ++i) {
        if (best[i] <= 0) continue;
        acc += best[i], pick = i;
        if (acc > target) break;
      }
    } else {
      for (std::size_t i = 0; i < n && pick == n; ++i)
        if (!chosen[i]) pick = i;
    }
    c.push_back(P[pick]), nb.push_back(N[pick]), chosen[pick] = 1;
  }
  fg::KMeansResult r;
  r.labels.assign(n, -1);
  std::vector<long> cnt(K);
  r.status = fg::KMeansResult::Status::iteration_cap;
  for (int it = 0; it < o.max_iterations; ++it) {
    r.iterations = it + 1;
    all_d(c, nb, D);
    const std::vector<int> prev = r.labels;
    for (std::size_t i = 0; i < n; ++i) {
      std::size_t a = 0;
      for (std::size_t l = 1; l < K; ++l)
        if (D[i * K + l] < D[i * K + a]) a = l;
      r.labels[i] = static_cast<int>(a);
    }
    for (std::size_t l = 0; l < K; ++l) {
      std::fill(cnt.begin(), cnt.end(), 0);
      for (std::size_t i = 0; i < n; ++i) ++cnt[r.labels[i]];
      if (cnt[l] > 0) continue;
      std::size_t far = n;
      double fd = -1;
      for (std::size_t i = 0; i < n; ++i)
        if (cnt[r.labels[i]] > 1 && D[i * K + r.labels[i]] > fd) fd = D[i * K + r.labels[i]], far = i;
      if (far < n) r.labels[far] = static_cast<int>(l);
    }
    const bool changed = r.labels != prev;
    double move = 0;
    for (std::size_t l = 0; l < K; ++l) {
      V ps = V::Zero(), ns = V::Zero();
      Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
      long m = 0;
      for (std::size_t i = 0; i < n; ++i)
        if (r.labels[i] == static_cast<int>(l)) {
          ps += P[i], ns += N[i], ++m;
          if (o.normals == fg::NormalMode::unoriented) outer += N[i] * N[i].transpose();
        }
      cnt[l] = m;
      if (m == 0) continue;
      const V pc = ps / static_cast<double>(m);
      V nc = nb[l];
      if (o.normals == fg::NormalMode::oriented) {
        if (ns.norm() > 1e-12) nc = ns / ns.norm();
      } else {
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(outer);
        V v = es.eigenvectors().col(2).normalized();
        double sg = v.dot(ns);
        if (std::abs(sg) <= 1e-12) sg = std::abs(v[0]) > 1e-12 ? v[0] : (std::abs(v[1]) > 1e-12 ? v[1] : v[2]);
        nc = sg < 0 ? V(-v) : v;
      }
      move = std::max({move, (pc - c[l]).norm(), (nc - nb[l]).norm()});
      c[l] = pc, nb[l] = nc;
    }
    if (!changed && move <= o.tolerance) {
      r.status = fg::KMeansResult::Status::converged;
      break;
    }
  }
  r.centers = c, r.normals = nb, r.sizes.assign(cnt.begin(), cnt.end());
  return r;
}

TEST(NormalKMeans, IdenticalToTheAllPairsArccosAlgorithm) {
  int runs = 0;
  for (auto mode : {fg::NormalMode::oriented, fg::NormalMode::unoriented})
    for (double alpha : {0.0, 0.05, 0.3, 0.6, 0.95, 1.0})
      for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        std::vector<V> P, N;
        cloud(seed + 10, 700, P, N);
        // Jitter the normals so that angles vary continuously (not only four directions).
        std::mt19937_64 g(seed);
        for (auto& nrm : N) nrm = (nrm + 0.3 * V(fg::uniform01(g()) - 0.5, fg::uniform01(g()) - 0.5, fg::uniform01(g()) - 0.5)).normalized();
        fg::KMeansOptions o;
        o.k = 2 + static_cast<int>(seed) * 2, o.alpha = alpha, o.normals = mode, o.seed = seed, o.max_iterations = 60;
        const fg::KMeansResult a = fg::normal_kmeans(P, N, o), b = reference_kmeans(P, N, o);
        ASSERT_EQ(a.labels, b.labels) << alpha << " " << seed;
        ASSERT_EQ(a.iterations, b.iterations);
        ASSERT_EQ(a.sizes, b.sizes);
        ASSERT_EQ(a.status, b.status);
        for (int l = 0; l < o.k; ++l) {
          ASSERT_EQ(a.centers[l], b.centers[l]);  // exact: same sums in the same order
          ASSERT_EQ(a.normals[l], b.normals[l]);
        }
        ++runs;
      }
  EXPECT_EQ(runs, 36);
}

// Larger clouds, so that the pruned maxima (point and normal cells) and the bounds kept across
// iterations (Hamerly's and Elkan's) are exercised: a blade-like shell (both faces, curved),
// normals stored at float precision (|n| up to 1e-7 off 1, where the triangle inequality of the
// true angle does not hold for the computed arccos without the slack), K from 1 to 16.
TEST(NormalKMeans, IdenticalToTheAllPairsAlgorithmOnLargerClouds) {
  std::vector<V> P, N;
  {
    const fgtest::Shell sh = fgtest::make_shell(8, 9);
    P = sh.points, N = sh.normals;
  }
  ASSERT_GT(P.size(), 2000u);
  std::vector<V> Nf(N.size());
  for (std::size_t i = 0; i < N.size(); ++i)
    Nf[i] = V(static_cast<float>(N[i].x()), static_cast<float>(N[i].y()), static_cast<float>(N[i].z()));
  double dev = 0;
  for (const V& n : Nf) dev = std::max(dev, std::abs(n.norm() - 1.0));
  EXPECT_GT(dev, 1e-9);  // the float normals are not unit to double precision
  int runs = 0;
  for (int normals_kind = 0; normals_kind < 2; ++normals_kind)
    for (auto mode : {fg::NormalMode::oriented, fg::NormalMode::unoriented})
      for (double alpha : {0.0, 0.15, 0.5, 0.9})
        for (int k : {1, 3, 7, 16}) {
          fg::KMeansOptions o;
          o.k = k, o.alpha = alpha, o.normals = mode, o.seed = static_cast<std::uint64_t>(k + runs), o.max_iterations = 80;
          const std::vector<V>& NN = normals_kind ? Nf : N;
          // Half the runs without the k-means++ columns and Elkan bounds (the large-cloud path).
          if (runs % 2) o.pair_budget = 0;
          const fg::KMeansResult a = fg::normal_kmeans(P, NN, o), b = reference_kmeans(P, NN, o);
          ASSERT_EQ(a.labels, b.labels) << alpha << " " << k << " " << normals_kind;
          ASSERT_EQ(a.iterations, b.iterations);
          ASSERT_EQ(a.status, b.status);
          for (int l = 0; l < k; ++l) {
            ASSERT_EQ(a.centers[l], b.centers[l]);
            ASSERT_EQ(a.normals[l], b.normals[l]);
          }
          ++runs;
        }
  EXPECT_EQ(runs, 64);
}

// The buffers and cell structures are reused between calls on one thread: a second cloud, then
// the first again, must give what fresh calls give.
TEST(NormalKMeans, ReusedBuffersDoNotLeakBetweenClouds) {
  std::vector<V> P1, N1, P2, N2;
  cloud(21, 3000, P1, N1);
  cloud(22, 2500, P2, N2);
  fg::KMeansOptions o;
  o.k = 5, o.alpha = 0.4;
  const auto a1 = fg::normal_kmeans(P1, N1, o);
  const auto a2 = fg::normal_kmeans(P2, N2, o);
  N1[17] = (N1[17] + V(0.1, 0, 0)).normalized();  // same size, one normal changed
  const auto a3 = fg::normal_kmeans(P1, N1, o);
  EXPECT_EQ(a2.labels, reference_kmeans(P2, N2, o).labels);
  EXPECT_EQ(a3.labels, reference_kmeans(P1, N1, o).labels);
  EXPECT_NE(a1.iterations, 0);
}

TEST(NormalKMeans, SameResultWithOneThread) {
  std::vector<V> P, N;
  cloud(5, 5000, P, N);
  fg::KMeansOptions o;
  o.k = 6, o.alpha = 0.4;
  const auto a = fg::normal_kmeans(P, N, o);
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const auto b = fg::normal_kmeans(P, N, o);
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_EQ(a.centers, b.centers);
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

// Weights (KMeansOptions::weights): all ones are the unweighted k-means, bit for bit.
TEST(NormalKMeansWeights, OnesGiveTheUnweightedResult) {
  for (auto mode : {fg::NormalMode::oriented, fg::NormalMode::unoriented})
    for (double alpha : {0.0, 0.4, 0.8})
      for (std::uint64_t seed = 1; seed <= 4; ++seed) {
        std::vector<V> P, N;
        cloud(seed, 900, P, N);
        fg::KMeansOptions o;
        o.k = 5, o.alpha = alpha, o.normals = mode, o.seed = seed;
        const fg::KMeansResult a = fg::normal_kmeans(P, N, o);
        const std::vector<double> ones(P.size(), 1.0);
        o.weights = &ones;
        const fg::KMeansResult b = fg::normal_kmeans(P, N, o);
        ASSERT_EQ(a.labels, b.labels) << alpha << " " << seed;
        for (int l = 0; l < 5; ++l) {
          EXPECT_EQ(a.centers[l], b.centers[l]);
          EXPECT_EQ(a.normals[l], b.normals[l]);
        }
      }
}

// Weighted: the assignment is still eq. 5's argmin, the centres are the weighted means (eq. 6
// with weights), the sizes still count points; uneven weights change the clustering.
TEST(NormalKMeansWeights, CentresAreWeightedMeansAndAssignmentIsArgmin) {
  int differs = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    std::vector<V> P, N;
    cloud(seed, 800, P, N);
    std::vector<double> w(P.size());
    std::mt19937_64 g(seed + 100);
    for (std::size_t i = 0; i < w.size(); ++i) w[i] = P[i].x() > 1.0 ? 20.0 : 0.05 + fg::uniform01(g());
    fg::KMeansOptions o;
    o.k = 4, o.alpha = 0.3, o.seed = seed;
    const fg::KMeansResult plain = fg::normal_kmeans(P, N, o);
    o.weights = &w;
    const fg::KMeansResult r = fg::normal_kmeans(P, N, o);
    ASSERT_EQ(r.status, fg::KMeansResult::Status::converged);
    expect_assignment_is_argmin(P, N, r, o.alpha, o.normals);
    for (int l = 0; l < 4; ++l) {
      V ps = V::Zero(), ns = V::Zero();
      double ws = 0.0;
      long m = 0;
      for (std::size_t i = 0; i < P.size(); ++i)
        if (r.labels[i] == l) ps += w[i] * P[i], ns += w[i] * N[i], ws += w[i], ++m;
      ASSERT_GT(m, 0);
      EXPECT_EQ(m, r.sizes[l]);
      EXPECT_LT((ps / ws - r.centers[l]).norm(), 1e-12);
      if (ns.norm() > 1e-9) {
        EXPECT_LT((ns.normalized() - r.normals[l]).norm(), 1e-12);
      }
    }
    differs += plain.labels != r.labels;
  }
  EXPECT_GT(differs, 0);  // the weights are used
}

TEST(NormalKMeansWeights, RejectsBadWeights) {
  std::vector<V> P, N;
  cloud(1, 40, P, N);
  fg::KMeansOptions o;
  o.k = 3;
  for (const double bad : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    std::vector<double> w(P.size(), 1.0);
    w[7] = bad;
    o.weights = &w;
    EXPECT_THROW(fg::normal_kmeans(P, N, o), std::invalid_argument) << bad;
  }
  const std::vector<double> short_w(P.size() - 1, 1.0);
  o.weights = &short_w;
  EXPECT_THROW(fg::normal_kmeans(P, N, o), std::invalid_argument);
}

// A unit square as two triangles, plus an unused vertex: each vertex has a third of the area of
// the triangles that use it; the unused one gets the smallest positive share.
TEST(MeshVertexAreas, ThirdOfEachTriangleAndPositiveForUnused) {
  const std::vector<V> P = {V(0, 0, 0), V(1, 0, 0), V(1, 1, 0), V(0, 1, 0), V(5, 5, 5)};
  const std::vector<std::array<int, 3>> F = {{0, 1, 2}, {0, 2, 3}};
  const std::vector<double> a = fg::mesh_vertex_areas(P, F);
  ASSERT_EQ(a.size(), 5u);
  EXPECT_NEAR(a[0], 1.0 / 3.0, 1e-15);
  EXPECT_NEAR(a[1], 1.0 / 6.0, 1e-15);
  EXPECT_NEAR(a[2], 1.0 / 3.0, 1e-15);
  EXPECT_NEAR(a[3], 1.0 / 6.0, 1e-15);
  EXPECT_NEAR(a[4], 1.0 / 6.0, 1e-15);
  EXPECT_NEAR(a[0] + a[1] + a[2] + a[3], 1.0, 1e-15);
  EXPECT_THROW(fg::mesh_vertex_areas(P, {{0, 1, 9}}), std::invalid_argument);
  const std::vector<double> none = fg::mesh_vertex_areas(P, {});
  for (const double x : none) EXPECT_EQ(x, 1.0);
}

TEST(Uniform01, TopBitsInUnitInterval) {
  EXPECT_EQ(fg::uniform01(0), 0.0);
  EXPECT_LT(fg::uniform01(~0ULL), 1.0);
  EXPECT_EQ(fg::uniform01(1ULL << 63), 0.5);
}
}  // namespace

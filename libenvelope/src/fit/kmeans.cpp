#include "envelope/kmeans.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>

namespace fg {

double uniform01(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

double normal_angle(const Eigen::Vector3d& n, const Eigen::Vector3d& nbar, NormalMode mode) {
  double c = n.dot(nbar);
  if (mode == NormalMode::unoriented) c = std::abs(c);
  return std::acos(std::clamp(c, -1.0, 1.0));
}

namespace {

struct Workspace {
  const std::vector<Eigen::Vector3d>& P;
  const std::vector<Eigen::Vector3d>& N;
  NormalMode mode;
  double alpha;
  std::vector<double> theta, dist;  // N x L, row-major by point
};

// Fills theta/dist for the given centres and returns D (N x L) of eq. 5 with the global maxima.
void distances(Workspace& w, const std::vector<Eigen::Vector3d>& c, const std::vector<Eigen::Vector3d>& nb,
               std::vector<double>& D) {
  const std::size_t n = w.P.size(), L = c.size();
  w.theta.resize(n * L);
  w.dist.resize(n * L);
  D.resize(n * L);
  // Per-element writes and max-reductions only: the result does not depend on scheduling.
  using Pair = std::pair<double, double>;
  const Pair mx = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, n, 2048), Pair(0.0, 0.0),
      [&](const tbb::blocked_range<std::size_t>& r, Pair m) {
        for (std::size_t i = r.begin(); i != r.end(); ++i)
          for (std::size_t l = 0; l < L; ++l) {
            const double t = w.alpha > 0.0 ? normal_angle(w.N[i], nb[l], w.mode) : 0.0;
            const double d = (w.P[i] - c[l]).norm();
            w.theta[i * L + l] = t;
            w.dist[i * L + l] = d;
            m.first = std::max(m.first, t);
            m.second = std::max(m.second, d);
          }
        return m;
      },
      [](Pair a, Pair b) { return Pair(std::max(a.first, b.first), std::max(a.second, b.second)); });
  const double tmax = mx.first, dmax = mx.second;
  const double ta = tmax > 0.0 ? w.alpha / tmax : 0.0;
  const double da = dmax > 0.0 ? (1.0 - w.alpha) / dmax : 0.0;
  for (std::size_t k = 0; k < n * L; ++k) D[k] = ta * w.theta[k] + da * w.dist[k];
}

Eigen::Vector3d mean_normal(const Eigen::Matrix3d& outer, const Eigen::Vector3d& sum, NormalMode mode,
                            const Eigen::Vector3d& previous) {
  if (mode == NormalMode::oriented) {
    const double len = sum.norm();
    return len > 1e-12 ? Eigen::Vector3d(sum / len) : previous;  // opposite faces cancel: keep
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(outer);
  Eigen::Vector3d v = es.eigenvectors().col(2).normalized();
  double s = v.dot(sum);
  if (std::abs(s) <= 1e-12) s = std::abs(v[0]) > 1e-12 ? v[0] : (std::abs(v[1]) > 1e-12 ? v[1] : v[2]);
  return s < 0 ? Eigen::Vector3d(-v) : v;
}

}  // namespace

KMeansResult normal_kmeans(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                           const KMeansOptions& opt) {
  const std::size_t n = points.size();
  if (n == 0) throw std::invalid_argument("normal_kmeans: empty cloud");
  if (normals.size() != n)
    throw std::invalid_argument("normal_kmeans: " + std::to_string(normals.size()) + " normals for " +
                                std::to_string(n) + " points");
  if (opt.k < 1 || static_cast<std::size_t>(opt.k) > n)
    throw std::invalid_argument("normal_kmeans: K = " + std::to_string(opt.k) + " must be in [1, " +
                                std::to_string(n) + "] (number of points)");
  if (!(opt.alpha >= 0.0 && opt.alpha <= 1.0))
    throw std::invalid_argument("normal_kmeans: alpha must be in [0, 1], got " + std::to_string(opt.alpha));
  const std::size_t K = static_cast<std::size_t>(opt.k);
  Workspace w{points, normals, opt.normals, opt.alpha, {}, {}};
  KMeansResult r;

  // k-means++ on D.
  std::mt19937_64 rng(opt.seed);
  std::vector<Eigen::Vector3d> c, nb;
  std::vector<char> chosen(n, 0);
  {
    const std::size_t first = std::min(n - 1, static_cast<std::size_t>(uniform01(rng()) * static_cast<double>(n)));
    c.push_back(points[first]);
    nb.push_back(normals[first]);
    chosen[first] = 1;
    std::vector<double> D, best(n);
    while (c.size() < K) {
      distances(w, c, nb, D);
      const std::size_t L = c.size();
      double total = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        double m = D[i * L];
        for (std::size_t l = 1; l < L; ++l) m = std::min(m, D[i * L + l]);
        best[i] = chosen[i] ? 0.0 : m * m;
        total += best[i];
      }
      std::size_t pick = n;
      if (total > 0.0) {
        const double target = uniform01(rng()) * total;
        double acc = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
          if (best[i] <= 0.0) continue;
          acc += best[i];
          pick = i;
          if (acc > target) break;
        }
      } else {
        for (std::size_t i = 0; i < n && pick == n; ++i)
          if (!chosen[i]) pick = i;
      }
      c.push_back(points[pick]);
      nb.push_back(normals[pick]);
      chosen[pick] = 1;
    }
  }

  r.labels.assign(n, -1);
  std::vector<double> D;
  std::vector<Eigen::Vector3d> psum(K);
  std::vector<Eigen::Vector3d> nsum(K);
  std::vector<Eigen::Matrix3d> outer(K);
  std::vector<long> cnt(K);
  r.status = KMeansResult::Status::iteration_cap;
  for (int it = 0; it < std::max(1, opt.max_iterations); ++it) {
    r.iterations = it + 1;
    distances(w, c, nb, D);
    const std::vector<int> previous = r.labels;
    for (std::size_t i = 0; i < n; ++i) {
      std::size_t arg = 0;
      for (std::size_t l = 1; l < K; ++l)
        if (D[i * K + l] < D[i * K + arg]) arg = l;
      r.labels[i] = static_cast<int>(arg);
    }
    // Empty clusters: re-seed with the farthest point (from its own centre), one at a time.
    for (std::size_t l = 0; l < K; ++l) {
      std::fill(cnt.begin(), cnt.end(), 0);
      for (std::size_t i = 0; i < n; ++i) ++cnt[r.labels[i]];
      if (cnt[l] > 0) continue;
      std::size_t far = n;
      double fd = -1.0;
      for (std::size_t i = 0; i < n; ++i) {
        const int li = r.labels[i];
        if (cnt[li] <= 1) continue;  // do not empty another cluster
        const double d = D[i * K + li];
        if (d > fd) fd = d, far = i;
      }
      if (far == n) continue;
      r.labels[far] = static_cast<int>(l);
    }
    // Compared after re-seeding, so a re-seed that repeats itself counts as stable.
    const bool changed = r.labels != previous;
    // Eq. 6.
    for (std::size_t l = 0; l < K; ++l) psum[l].setZero(), nsum[l].setZero(), outer[l].setZero(), cnt[l] = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const int l = r.labels[i];
      psum[l] += points[i];
      nsum[l] += normals[i];
      if (opt.normals == NormalMode::unoriented) outer[l] += normals[i] * normals[i].transpose();
      ++cnt[l];
    }
    double move = 0.0;
    for (std::size_t l = 0; l < K; ++l) {
      if (cnt[l] == 0) continue;
      const Eigen::Vector3d pc = psum[l] / static_cast<double>(cnt[l]);
      const Eigen::Vector3d nc = mean_normal(outer[l], nsum[l], opt.normals, nb[l]);
      move = std::max({move, (pc - c[l]).norm(), (nc - nb[l]).norm()});
      c[l] = pc;
      nb[l] = nc;
    }
    if (!changed && move <= opt.tolerance) {
      r.status = KMeansResult::Status::converged;
      break;
    }
  }
  r.centers = c;
  r.normals = nb;
  r.sizes.assign(cnt.begin(), cnt.end());
  return r;
}

}  // namespace fg

#include "envelope/kmeans.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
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

// One evaluation of eq. 5 for all points against the current centres, returning per point the
// smallest D_il and its lowest index l: the same values, bit for bit, as computing all N x L
// terms D_il = ta * theta_il + da * d_il (theta = normal_angle, d = ||p_i - pbar_l||), but with
// few arccos calls:
//  - the maxima of eq. 5 come from the cosines and squared distances: d_max = sqrt(max d^2)
//    (sqrt is correctly rounded, so monotone); theta_max = the largest arccos over the pairs
//    whose cosine is within 1e-12 of the smallest (arccos has slope <= -1 and glibc's error is
//    far below 1e-12, so no other pair can reach it);
//  - a pair is evaluated exactly only if a lower bound of its D_il does not exceed the exact D
//    of the best candidate: theta = 2 asin(s/2) >= s + s^3/24 + 3 s^5/640, s = sqrt(2 (1 - c))
//    (the asin series has positive coefficients), shrunk by 1e-9 relative for rounding. Pairs
//    skipped have D_il strictly above the minimum, so argmin and ties are unchanged.
struct Workspace {
  const std::vector<Eigen::Vector3d>& P;
  const std::vector<Eigen::Vector3d>& N;
  NormalMode mode;
  double alpha;
  std::vector<double> X, Y, Z, NX, NY, NZ;  // the points and normals, one array per coordinate
  std::vector<double> cosine, dist;        // L x N, by centre: clamped cosines, distances

  Workspace(const std::vector<Eigen::Vector3d>& p, const std::vector<Eigen::Vector3d>& nn, NormalMode m, double a)
      : P(p), N(nn), mode(m), alpha(a) {
    for (auto* v : {&X, &Y, &Z, &NX, &NY, &NZ}) v->resize(p.size());
    for (std::size_t i = 0; i < p.size(); ++i)
      X[i] = p[i].x(), Y[i] = p[i].y(), Z[i] = p[i].z(), NX[i] = nn[i].x(), NY[i] = nn[i].y(), NZ[i] = nn[i].z();
  }
};

void nearest(Workspace& w, const std::vector<Eigen::Vector3d>& c, const std::vector<Eigen::Vector3d>& nb,
             std::vector<int>& label, std::vector<double>& dmin) {
  const std::size_t n = w.P.size(), L = c.size();
  const bool angles = w.alpha > 0.0, unoriented = w.mode == NormalMode::unoriented;
  w.cosine.resize(n * L);
  w.dist.resize(n * L);
  label.resize(n);
  dmin.resize(n);
  // Per-element writes and min/max reductions only: the result does not depend on scheduling.
  // The sums are in Eigen's order for Vector3d ((x^2 + y^2) + z^2, the same for dot), so the
  // values equal (p - c).norm() and normal_angle's n . nbar bit for bit (kmeans_test checks).
  using Pair = std::pair<double, double>;  // (smallest cosine, largest squared distance)
  const Pair mx = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, n, 2048), Pair(2.0, 0.0),
      [&](const tbb::blocked_range<std::size_t>& r, Pair m) {
        const std::size_t b = r.begin(), e = r.end();
        for (std::size_t l = 0; l < L; ++l) {
          const double cx = c[l].x(), cy = c[l].y(), cz = c[l].z();
          double* dl = w.dist.data() + l * n;
          double mxd = 0.0;
          for (std::size_t i = b; i < e; ++i) {
            const double x = w.X[i] - cx, y = w.Y[i] - cy, z = w.Z[i] - cz;
            const double d2 = (x * x + y * y) + z * z;
            dl[i] = std::sqrt(d2);
            mxd = std::max(mxd, d2);
          }
          m.second = std::max(m.second, mxd);
          if (!angles) continue;
          const double bx = nb[l].x(), by = nb[l].y(), bz = nb[l].z();
          double* cl = w.cosine.data() + l * n;
          double mnc = 2.0;
          for (std::size_t i = b; i < e; ++i) {
            double cs = (w.NX[i] * bx + w.NY[i] * by) + w.NZ[i] * bz;
            if (unoriented) cs = std::abs(cs);
            cs = std::clamp(cs, -1.0, 1.0);
            cl[i] = cs;
            mnc = std::min(mnc, cs);
          }
          m.first = std::min(m.first, mnc);
        }
        return m;
      },
      [](Pair a, Pair b) { return Pair(std::min(a.first, b.first), std::max(a.second, b.second)); });
  const double dmax = std::sqrt(mx.second);
  double tmax = 0.0;
  if (angles) {
    const double cut = mx.first + 1e-12;
    tmax = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, n * L, 8192), 0.0,
        [&](const tbb::blocked_range<std::size_t>& r, double m) {
          for (std::size_t k = r.begin(); k != r.end(); ++k)
            if (w.cosine[k] <= cut) m = std::max(m, std::acos(w.cosine[k]));
          return m;
        },
        [](double a, double b) { return std::max(a, b); });
  }
  const double ta = tmax > 0.0 ? w.alpha / tmax : 0.0;
  const double da = dmax > 0.0 ? (1.0 - w.alpha) / dmax : 0.0;
  auto exact = [&](std::size_t k) {
    const double t = angles ? std::acos(w.cosine[k]) : 0.0;
    return ta * t + da * w.dist[k];  // eq. 5
  };
  constexpr double shrink = 1.0 - 1e-9;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      std::size_t first = 0;  // the nearest centre by distance: usually the answer
      for (std::size_t l = 1; l < L; ++l)
        if (w.dist[l * n + i] < w.dist[first * n + i]) first = l;
      std::size_t arg = first;
      double best = exact(first * n + i);
      for (std::size_t l = 0; l < L; ++l) {
        const std::size_t k = l * n + i;
        if (l == first || da * w.dist[k] * shrink > best) continue;  // the angle term is >= 0
        if (ta > 0.0) {
          const double s = std::sqrt(std::max(0.0, 2.0 * (1.0 - w.cosine[k]))), s2 = s * s;
          const double t = s * (1.0 + s2 * (1.0 / 24.0 + s2 * (3.0 / 640.0)));
          if ((ta * t + da * w.dist[k]) * shrink > best) continue;
        }
        const double v = exact(k);
        if (v < best || (v == best && l < arg)) best = v, arg = l;
      }
      label[i] = static_cast<int>(arg);
      dmin[i] = best;
    }
  });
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
  Workspace w(points, normals, opt.normals, opt.alpha);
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
    std::vector<double> dmin, best(n);
    std::vector<int> lab;
    while (c.size() < K) {
      nearest(w, c, nb, lab, dmin);
      double total = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        best[i] = chosen[i] ? 0.0 : dmin[i] * dmin[i];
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
  std::vector<double> dmin;
  std::vector<int> previous;
  std::vector<Eigen::Vector3d> psum(K);
  std::vector<Eigen::Vector3d> nsum(K);
  std::vector<Eigen::Matrix3d> outer(K);
  std::vector<long> cnt(K);
  r.status = KMeansResult::Status::iteration_cap;
  for (int it = 0; it < std::max(1, opt.max_iterations); ++it) {
    r.iterations = it + 1;
    previous.swap(r.labels);
    nearest(w, c, nb, r.labels, dmin);
    // Empty clusters: re-seed with the farthest point (largest D to its own centre), one at a
    // time. A re-seeded point is alone in its new cluster, so it is never picked again and
    // dmin (its D to its old centre) is never read for it.
    std::fill(cnt.begin(), cnt.end(), 0);
    for (std::size_t i = 0; i < n; ++i) ++cnt[r.labels[i]];
    for (std::size_t l = 0; l < K; ++l) {
      if (cnt[l] > 0) continue;
      std::size_t far = n;
      double fd = -1.0;
      for (std::size_t i = 0; i < n; ++i) {
        const int li = r.labels[i];
        if (cnt[li] <= 1) continue;  // do not empty another cluster
        if (dmin[i] > fd) fd = dmin[i], far = i;
      }
      if (far == n) continue;
      --cnt[r.labels[far]];
      ++cnt[l];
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

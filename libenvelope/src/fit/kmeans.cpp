#include "envelope/fit/kmeans.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <memory>
#include <utility>

namespace fg {

double normal_angle(const Eigen::Vector3d& n, const Eigen::Vector3d& nbar, NormalMode mode) {
  double c = n.dot(nbar);
  if (mode == NormalMode::unoriented) c = std::abs(c);
  return std::acos(std::clamp(c, -1.0, 1.0));
}

namespace {

using V = Eigen::Vector3d;

// ---- Exact evaluation of eq. 5 with few arccos calls and few distance computations ----------
// Every decision below gives the same result, bit for bit, as computing all N x L terms
//   D_il = ta * theta_il + da * d_il,  ta = alpha / theta_max,  da = (1 - alpha) / d_max,
//   theta_il = arccos(clamp(n_i . nbar_l)) (|.| unoriented),  d_il = ||p_i - pbar_l||
// (kmeans_test checks it against that all-pairs algorithm). The sums are in Eigen's order for
// Vector3d ((x^2 + y^2) + z^2, the same for dot), so the values equal (p - c).norm() and
// normal_angle's n . nbar. Three devices, each exact:
//  1. Angle bounds without arccos: theta = arccos c = 2 asin(s/2), s = sqrt(2 (1 - c)) (the chord).
//     The asin series has positive coefficients, so its partial sum to x^5 is a lower bound, and
//     its tail beyond x^5 is at most x^7 (asin 1 - 1 - 1/6 - 3/40) for x = s/2 <= 1: an upper
//     bound, exact at x = 1. Both are widened by 1e-12 relative for rounding.
//  2. The maxima of eq. 5 by pruned scans: d_max over a grid of point cells (each cell's farthest
//     box corner bounds its points), the smallest cosine over cube-map cells of the normals (each
//     cell is a cap of directions around its mean normal with a cosine radius). Per centre the
//     cell with the best bound is scanned first, then only the cells whose bound can still reach
//     the running extreme (bounds widened by 1e-12). theta_max is the largest arccos over the pairs whose cosine
//     is within 1e-12 of the smallest (arccos has slope <= -1 and glibc's error is far below
//     1e-12, so no other pair can reach it).
//  3. Assignment bounds across iterations (Hamerly's and Elkan's algorithms, with one bound per
//     term of eq. 5): per point an upper bound of its own centre's d and theta; a lower bound hD
//     of the smallest D to any other centre (in the units of the current iteration: D in new
//     units >= min(ta'/ta, da'/da) x D in old ones, and a centre move of delta_d, delta_theta
//     lowers D by at most ta delta_theta + da delta_d); and per other centre lower bounds of d and
//     theta. When centres move, the triangle inequality (Euclidean, and the angle between unit
//     vectors, a metric on the sphere; unoriented: the angle to the nearer of +-nbar, also
//     1-Lipschitz in nbar) moves the bounds by the centre's movement. A point keeps its label
//     without a full evaluation when its own upper bound of D is below (1 - 1e-9) x every lower
//     bound (first hD, then the own centre re-evaluated, then centre by centre): its own D is then
//     strictly below every other D, so argmin and ties are unchanged. Otherwise it is evaluated
//     against all centres with the bounds of 1., arccos only for the centres whose lower bound
//     reaches the best upper bound (lowest index on exact ties, as the all-pairs algorithm).
//     The reference angle is arccos of the computed dot product of possibly non-unit input
//     normals, not the true angle: each bound move adds 2 eps, eps = 2.3 sqrt(e) + 1e-15 with
//     e the largest deviation of a computed cosine from the true one (norm errors of the inputs
//     plus rounding), because |arccos x - arccos y| <= pi sqrt(|x - y| / 2). Unit normals
//     (e ~ 1e-15) make eps ~ 1e-7; far-from-unit normals only loosen the bounds.
constexpr double kShrink = 1.0 - 1e-9;
constexpr double kGrow = 1.0 + 1e-9;
constexpr double kTail = 2.0 * (M_PI / 2.0 - 1.0 - 1.0 / 6.0 - 3.0 / 40.0) / 128.0;  // x^7 -> s^7
constexpr double kFar = 1e300;  // "no other centre" (K = 1): finite, so 0 * kFar = 0

inline double chord(double c) { return std::sqrt(std::max(0.0, 2.0 * (1.0 - c))); }
inline double angle_lo(double s) {
  const double s2 = s * s;
  return s * (1.0 + s2 * (1.0 / 24.0 + s2 * (3.0 / 640.0))) * (1.0 - 1e-12);
}
inline double angle_hi(double s) {
  const double s2 = s * s;
  return s * (1.0 + s2 * (1.0 / 24.0 + s2 * (3.0 / 640.0 + s2 * kTail))) * (1.0 + 1e-12);
}

struct Cloud {
  std::size_t n = 0;
  bool unoriented = false;
  std::vector<double> X, Y, Z, NX, NY, NZ;  // the points and normals, one array per coordinate
  double dist(std::size_t i, const V& c) const {
    const double x = X[i] - c.x(), y = Y[i] - c.y(), z = Z[i] - c.z();
    return std::sqrt((x * x + y * y) + z * z);
  }
  double dist2(std::size_t i, const V& c) const {
    const double x = X[i] - c.x(), y = Y[i] - c.y(), z = Z[i] - c.z();
    return (x * x + y * y) + z * z;
  }
  double cosine(std::size_t i, const V& b) const {
    double cs = (NX[i] * b.x() + NY[i] * b.y()) + NZ[i] * b.z();
    if (unoriented) cs = std::abs(cs);
    return std::clamp(cs, -1.0, 1.0);
  }
};

// Point indices grouped by cell (counting sort, input order within a cell): on return
// count[k] .. count[k + 1] is cell k's range in the result. count[k + 1] holds cell k's size on entry.
std::vector<std::size_t> by_cell(const std::vector<int>& cell, std::vector<std::size_t>& count) {
  for (std::size_t k = 1; k < count.size(); ++k) count[k] += count[k - 1];
  std::vector<std::size_t> fill(count.begin(), count.end() - 1), all(cell.size());
  for (std::size_t i = 0; i < cell.size(); ++i) all[fill[static_cast<std::size_t>(cell[i])]++] = i;
  return all;
}

// Point cells: a G^3 grid over the bounding box, members by cell, each cell's member box.
struct PointCells {
  std::vector<std::size_t> order, start;  // members of cell k: order[start[k] .. start[k+1])
  std::vector<V> lo, hi;                  // member bounding box per non-empty cell
  explicit PointCells(const Cloud& w) {
    V bmin(w.X[0], w.Y[0], w.Z[0]), bmax = bmin;
    for (std::size_t i = 0; i < w.n; ++i) {
      const V p(w.X[i], w.Y[i], w.Z[i]);
      bmin = bmin.cwiseMin(p), bmax = bmax.cwiseMax(p);
    }
    const int G = std::clamp(static_cast<int>(std::cbrt(static_cast<double>(w.n) / 32.0)), 1, 16);
    const V ext = (bmax - bmin).cwiseMax(V::Constant(1e-300));
    std::vector<int> cell(w.n);
    std::vector<std::size_t> count(static_cast<std::size_t>(G) * G * G + 1, 0);
    for (std::size_t i = 0; i < w.n; ++i) {
      int g[3];
      const double q[3] = {w.X[i], w.Y[i], w.Z[i]};
      for (int a = 0; a < 3; ++a) g[a] = std::clamp(static_cast<int>((q[a] - bmin[a]) / ext[a] * G), 0, G - 1);
      cell[i] = (g[0] * G + g[1]) * G + g[2];
      ++count[cell[i] + 1];
    }
    const std::vector<std::size_t> all = by_cell(cell, count);
    for (std::size_t k = 0; k + 1 < count.size(); ++k) {
      if (count[k] == count[k + 1]) continue;
      start.push_back(order.size());
      V l(kFar, kFar, kFar), h = -l;
      for (std::size_t j = count[k]; j < count[k + 1]; ++j) {
        const std::size_t i = all[j];
        order.push_back(i);
        const V p(w.X[i], w.Y[i], w.Z[i]);
        l = l.cwiseMin(p), h = h.cwiseMax(p);
      }
      lo.push_back(l), hi.push_back(h);
    }
    start.push_back(order.size());
  }
  std::size_t cells() const { return lo.size(); }
};

// Normal cells: cube-map faces split g x g; each cell a cap (mean direction m, cos radius).
struct NormalCells {
  std::vector<std::size_t> order, start;
  std::vector<V> m;
  std::vector<double> cosr, sinr;  // cosr <= 0 marks a cell with no useful bound
  explicit NormalCells(const Cloud& w) {
    constexpr int g = 8;
    std::vector<int> cell(w.n);
    std::vector<std::size_t> count(6 * g * g + 1, 0);
    for (std::size_t i = 0; i < w.n; ++i) {
      const double q[3] = {w.NX[i], w.NY[i], w.NZ[i]};
      int a = 0;
      for (int k = 1; k < 3; ++k)
        if (std::abs(q[k]) > std::abs(q[a])) a = k;
      const double big = std::abs(q[a]) > 0.0 ? std::abs(q[a]) : 1.0;
      const double u = q[(a + 1) % 3] / big, v = q[(a + 2) % 3] / big;
      const int cu = std::clamp(static_cast<int>((u + 1.0) * 0.5 * g), 0, g - 1);
      const int cv = std::clamp(static_cast<int>((v + 1.0) * 0.5 * g), 0, g - 1);
      const int face = 2 * a + (q[a] < 0.0 ? 1 : 0);
      cell[i] = (face * g + cu) * g + cv;
      ++count[cell[i] + 1];
    }
    const std::vector<std::size_t> all = by_cell(cell, count);
    for (std::size_t k = 0; k + 1 < count.size(); ++k) {
      if (count[k] == count[k + 1]) continue;
      start.push_back(order.size());
      V sum = V::Zero();
      for (std::size_t j = count[k]; j < count[k + 1]; ++j) {
        const std::size_t i = all[j];
        order.push_back(i);
        sum += V(w.NX[i], w.NY[i], w.NZ[i]);
      }
      const double len = sum.norm();
      const V dir = len > 1e-9 ? V(sum / len) : V(w.NX[all[count[k]]], w.NY[all[count[k]]], w.NZ[all[count[k]]]).normalized();
      // cos radius over the true unit directions (bounds hold for the unit vectors; the
      // deviation of the computed cosines is covered by the caller's 1e-12 widening and eps).
      double cr = 1.0;
      for (std::size_t j = count[k]; j < count[k + 1]; ++j) {
        const std::size_t i = all[j];
        const V nu = V(w.NX[i], w.NY[i], w.NZ[i]);
        const double len2 = nu.norm();
        cr = std::min(cr, len2 > 0.0 ? dir.dot(nu) / len2 : -1.0);
      }
      cr -= 1e-12;
      m.push_back(dir);
      cosr.push_back(cr);
      sinr.push_back(cr > 0.0 ? std::sqrt(std::max(0.0, 1.0 - cr * cr)) * (1.0 + 1e-12) + 1e-15 : 2.0);
    }
    start.push_back(order.size());
  }
  std::size_t cells() const { return m.size(); }
  // A lower bound of the computed cosine (clamped, |.| when unoriented) of every member with b,
  // for unit normals up to `slack` (the caller's deviation bound e).
  double lower(std::size_t k, const V& b, bool unoriented, double slack) const {
    if (cosr[k] <= 0.0) return -1.0 - slack;
    const double mb = m[k].dot(b), perp = std::sqrt(std::max(0.0, 1.0 - mb * mb));
    const double lo = (mb >= 0.0 ? cosr[k] * mb : mb) - sinr[k] * perp - 1e-12 - slack;
    if (!unoriented) return lo;
    const double hi = (mb >= 0.0 ? mb : cosr[k] * mb) + sinr[k] * perp + 1e-12 + slack;
    return lo > 0.0 ? lo : (hi < 0.0 ? -hi : -slack);
  }
};

struct Engine {
  Cloud w;
  double alpha = 0.0;
  bool track = false;  // alpha > 0: the angle term exists (its bounds are kept)
  double eps = 0.0;    // angle slack per bound move (header comment, 3.)
  double deps = 0.0;   // distance slack per bound move
  double slack = 0.0;  // cosine deviation e of the inputs
  PointCells pc;
  NormalCells ncl;
  Engine(const std::vector<V>& P, const std::vector<V>& N, NormalMode mode)
      : w(make(P, N, mode)), pc(w), ncl(w) {
    double dev = 0.0, scale = 0.0;
    for (std::size_t i = 0; i < w.n; ++i) {
      dev = std::max(dev, std::abs(N[i].norm() - 1.0));
      scale = std::max(scale, P[i].cwiseAbs().maxCoeff());
    }
    slack = dev + 1e-15;
    eps = 2.3 * std::sqrt(slack + 4e-16) + 1e-15;
    deps = 1e-12 * (scale + 1e-300);
  }
  // Built for exactly these inputs (the cells depend on nothing else).
  bool same(const std::vector<V>& P, const std::vector<V>& N, NormalMode mode) const {
    if (P.size() != w.n || (mode == NormalMode::unoriented) != w.unoriented) return false;
    for (std::size_t i = 0; i < w.n; ++i)
      if (w.X[i] != P[i].x() || w.Y[i] != P[i].y() || w.Z[i] != P[i].z() || w.NX[i] != N[i].x() ||
          w.NY[i] != N[i].y() || w.NZ[i] != N[i].z())
        return false;
    return true;
  }
  static Cloud make(const std::vector<V>& P, const std::vector<V>& N, NormalMode mode) {
    Cloud c;
    c.n = P.size();
    c.unoriented = mode == NormalMode::unoriented;
    for (auto* v : {&c.X, &c.Y, &c.Z, &c.NX, &c.NY, &c.NZ}) v->resize(c.n);
    for (std::size_t i = 0; i < c.n; ++i)
      c.X[i] = P[i].x(), c.Y[i] = P[i].y(), c.Z[i] = P[i].z(), c.NX[i] = N[i].x(), c.NY[i] = N[i].y(),
      c.NZ[i] = N[i].z();
    return c;
  }

  // max over points and centres of d^2 (exact): per centre the cell with the largest bound
  // first, then every cell whose bound reaches the running maximum (the order cannot matter).
  double max_dist2(const std::vector<V>& c) const {
    double m2 = 0.0;
    thread_local std::vector<double> ub;
    ub.resize(pc.cells());
    for (const V& cl : c) {
      std::size_t top = 0;
      for (std::size_t k = 0; k < pc.cells(); ++k) {
        const V f = (pc.lo[k] - cl).cwiseAbs().cwiseMax((pc.hi[k] - cl).cwiseAbs());
        ub[k] = ((f.x() * f.x() + f.y() * f.y()) + f.z() * f.z()) * (1.0 + 1e-12);
        if (ub[k] > ub[top]) top = k;
      }
      for (std::size_t j = pc.start[top]; j < pc.start[top + 1]; ++j) m2 = std::max(m2, w.dist2(pc.order[j], cl));
      for (std::size_t k = 0; k < pc.cells(); ++k) {
        if (k == top || ub[k] < m2) continue;
        for (std::size_t j = pc.start[k]; j < pc.start[k + 1]; ++j) m2 = std::max(m2, w.dist2(pc.order[j], cl));
      }
    }
    return m2;
  }

  // theta_max (exact, as described): 0 when the angle term is off. Per centre the cell with the
  // smallest cosine bound first, then every cell whose bound reaches the running minimum.
  double max_angle(const std::vector<V>& nb) const {
    if (!track) return 0.0;
    const std::size_t C = ncl.cells(), L = nb.size();
    thread_local std::vector<double> lb;
    lb.resize(C * L);
    double mn = 2.0;
    for (std::size_t l = 0; l < L; ++l) {
      double* b = lb.data() + l * C;
      std::size_t low = 0;
      for (std::size_t k = 0; k < C; ++k) {
        b[k] = ncl.lower(k, nb[l], w.unoriented, slack);
        if (b[k] < b[low]) low = k;
      }
      for (std::size_t j = ncl.start[low]; j < ncl.start[low + 1]; ++j) mn = std::min(mn, w.cosine(ncl.order[j], nb[l]));
      for (std::size_t k = 0; k < C; ++k) {
        if (k == low || b[k] > mn) continue;
        for (std::size_t j = ncl.start[k]; j < ncl.start[k + 1]; ++j) mn = std::min(mn, w.cosine(ncl.order[j], nb[l]));
      }
    }
    const double cut = mn + 1e-12;
    double tmax = 0.0;
    for (std::size_t l = 0; l < L; ++l)
      for (std::size_t k = 0; k < C; ++k) {
        if (lb[l * C + k] > cut) continue;
        for (std::size_t j = ncl.start[k]; j < ncl.start[k + 1]; ++j) {
          const double cs = w.cosine(ncl.order[j], nb[l]);
          if (cs <= cut) tmax = std::max(tmax, std::acos(cs));
        }
      }
    return tmax;
  }
};

// Exact argmin of eq. 5 for point i over all centres (lowest index on ties) with fresh bounds.
struct Bounds {
  double ud, ut;  // upper bounds of d and theta to the point's own centre
  double hD;      // lower bound of D to every other centre (Hamerly), current units
};
int evaluate_point(const Engine& e, std::size_t i, const std::vector<V>& c, const std::vector<V>& nb, double ta,
                   double da, Bounds& bd, double* exact_min = nullptr, double* ld = nullptr, double* lt = nullptr) {
  const std::size_t L = c.size();
  thread_local std::vector<double> buf;
  buf.resize(5 * L);
  double *d = buf.data(), *cs = d + L, *tl = cs + L, *th = tl + L, *hi = th + L;
  std::size_t b = 0;
  for (std::size_t l = 0; l < L; ++l) {
    d[l] = e.w.dist(i, c[l]);
    if (e.track) {
      cs[l] = e.w.cosine(i, nb[l]);
      const double s = chord(cs[l]);
      tl[l] = angle_lo(s), th[l] = angle_hi(s);
    } else {
      cs[l] = 1.0, tl[l] = th[l] = 0.0;
    }
    hi[l] = ta * th[l] + da * d[l];
    if (hi[l] < hi[b]) b = l;
  }
  const double cut = hi[b] * kGrow;
  std::size_t arg = b;
  double exact_b = -1.0;  // exact theta of arg when computed
  double best = 0.0;
  int candidates = 0;
  for (std::size_t l = 0; l < L; ++l)
    if ((ta * tl[l] + da * d[l]) * kShrink <= cut) ++candidates;
  if (candidates > 1 || exact_min) {
    best = kFar * 10;
    for (std::size_t l = 0; l < L; ++l) {
      if ((ta * tl[l] + da * d[l]) * kShrink > cut) continue;
      const double t = e.track ? std::acos(cs[l]) : 0.0;
      const double v = ta * t + da * d[l];  // eq. 5
      if (v < best) best = v, arg = l, exact_b = t;
    }
    if (exact_min) *exact_min = best;
  }
  bd.ud = d[arg];
  bd.ut = exact_b >= 0.0 ? exact_b : th[arg];
  if (ld)
    for (std::size_t l = 0; l < L; ++l) ld[l] = d[l], lt[l] = tl[l];
  return static_cast<int>(arg);
}

// Buffers reused across calls on one thread (fresh pages cost more than the k-means itself on
// small clouds), with the engine of the last cloud. A call that finds them in use (TBB may run
// another k-means on this thread while one waits in a parallel loop) takes private ones.
struct Scratch {
  bool busy = false;
  std::unique_ptr<Engine> engine;
  std::vector<double> D, C, TL, TH, TX, best, SD, ST, dmin;
  std::vector<Bounds> bd;
  std::vector<char> chosen, valid;
  std::vector<int> previous;
};
struct ScratchLease {
  Scratch own;
  Scratch* s;
  ScratchLease() {
    thread_local Scratch shared;
    s = shared.busy ? &own : &shared;
    s->busy = true;
  }
  ~ScratchLease() { s->busy = false; }
};

// The scale factors of eq. 5 for the current centres.
std::pair<double, double> scales(const Engine& e, const std::vector<V>& c, const std::vector<V>& nb) {
  const double dmax = std::sqrt(e.max_dist2(c));
  const double tmax = e.max_angle(nb);
  const double ta = tmax > 0.0 ? e.alpha / tmax : 0.0;
  const double da = dmax > 0.0 ? (1.0 - e.alpha) / dmax : 0.0;
  return {ta, da};
}

// The k-means' own eq. 6 normal of a cluster, in its NormalMode: oriented, the normalised sum
// (the previous nbar when opposite faces cancel it); unoriented, the principal eigenvector of
// sum n n^T signed along the sum (else the first nonzero component positive). Not the fit's
// mode_free_cluster_normal (fit_envelope.cpp): that one does not know the mode the labels came
// from; see docs/design.md, eq. 6.
Eigen::Vector3d kmeans_update_normal(const Eigen::Matrix3d& outer, const Eigen::Vector3d& sum, NormalMode mode,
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


void check_arguments(const std::vector<V>& points, const std::vector<V>& normals, const KMeansOptions& opt) {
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
  if (opt.weights) {
    if (opt.weights->size() != n)
      throw std::invalid_argument("normal_kmeans: " + std::to_string(opt.weights->size()) + " weights for " +
                                  std::to_string(n) + " points");
    for (const double w : *opt.weights)
      if (!(w > 0.0) || !std::isfinite(w)) throw std::invalid_argument("normal_kmeans: weights must be finite and > 0");
  }
}

// k-means++ on D: per chosen centre a column of d_il and cosines (arccos cached when needed),
// so a round costs one new column plus the bound checks; the maxima are running extremes.
// Column l: d_il, cosine, its arccos bounds, the exact arccos once needed (-1 = not yet).
struct SeedColumns {
  const Engine& e;
  Scratch& S;
  const std::size_t n;
  const bool on;  // n K <= pair_budget; else each round evaluates every centre afresh
  std::size_t cols = 0;
  double dmax = 0.0, mincos = 2.0;

  SeedColumns(const Engine& e, Scratch& S, std::size_t n, std::size_t K, std::size_t pair_budget)
      : e(e), S(S), n(n), on(n * K <= pair_budget) {
    if (on) {
      S.D.resize(n * K), S.C.resize(n * K), S.TL.resize(n * K), S.TH.resize(n * K), S.TX.resize(n * K);
    }
  }

  void add(const V& cl, const V& bl) {
    if (!on) return;
    double *D = S.D.data() + cols * n, *C = S.C.data() + cols * n, *TL = S.TL.data() + cols * n,
           *TH = S.TH.data() + cols * n, *TX = S.TX.data() + cols * n;
    ++cols;
    using Pair = std::pair<double, double>;
    const Pair m = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, n, 4096), Pair(0.0, 2.0),
        [&](const tbb::blocked_range<std::size_t>& rg, Pair acc) {
          for (std::size_t i = rg.begin(); i != rg.end(); ++i) {
            D[i] = e.w.dist(i, cl);
            acc.first = std::max(acc.first, D[i]);
            TX[i] = -1.0;
            if (e.track) {
              C[i] = e.w.cosine(i, bl), acc.second = std::min(acc.second, C[i]);
              const double sc = chord(C[i]);
              TL[i] = angle_lo(sc), TH[i] = angle_hi(sc);
            } else {
              C[i] = 1.0, TL[i] = TH[i] = 0.0;
            }
          }
          return acc;
        },
        [](Pair a, Pair b) { return Pair(std::max(a.first, b.first), std::min(a.second, b.second)); });
    dmax = std::max(dmax, m.first);  // max d = sqrt(max d^2): sqrt is monotone
    mincos = std::min(mincos, m.second);
  }

  // The scale factors of eq. 5 over the first L columns.
  std::pair<double, double> scales(std::size_t L) const {
    double tmax = 0.0;
    if (e.track) {
      const double cut = mincos + 1e-12;
      for (std::size_t k = 0; k < L * n; ++k)
        if (S.C[k] <= cut) tmax = std::max(tmax, std::acos(S.C[k]));
    }
    const double ta = tmax > 0.0 ? e.alpha / tmax : 0.0;
    const double da = dmax > 0.0 ? (1.0 - e.alpha) / dmax : 0.0;
    return {ta, da};
  }

  // The smallest exact D_il of point i over the first L centres, arccos only where a bound can
  // reach it.
  double nearest(std::size_t i, std::size_t L, double ta, double da) const {
    double hb = kFar;
    for (std::size_t l = 0, k = i; l < L; ++l, k += n) {
      const double t = S.TX[k] >= 0.0 ? S.TX[k] : S.TH[k];
      hb = std::min(hb, ta * t + da * S.D[k]);
    }
    const double cut = hb * kGrow;
    double m = kFar * 10;
    for (std::size_t l = 0, k = i; l < L; ++l, k += n) {
      if ((ta * S.TL[k] + da * S.D[k]) * kShrink > cut) continue;
      double t = 0.0;
      if (e.track) {
        if (S.TX[k] < 0.0) S.TX[k] = std::acos(S.C[k]);
        t = S.TX[k];
      }
      m = std::min(m, ta * t + da * S.D[k]);  // eq. 5
    }
    return m;
  }
};

// The next k-means++ centre: a point drawn with probability proportional to best (D^2 to the
// nearest chosen centre); the first unchosen point when every D is 0.
std::size_t draw_seed(const std::vector<double>& best, const std::vector<char>& chosen, std::mt19937_64& rng) {
  const std::size_t n = best.size();
  double total = 0.0;
  for (std::size_t i = 0; i < n; ++i) total += best[i];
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
  return pick;
}

// Initialisation (k-means++ on D): the K starting centres c and normals nb.
void init_centres(const Engine& e, Scratch& S, const std::vector<V>& points, const std::vector<V>& normals,
                  const KMeansOptions& opt, std::size_t K, std::vector<V>& c, std::vector<V>& nb) {
  const std::size_t n = points.size();
  std::mt19937_64 rng(opt.seed);
  std::vector<char> chosen(n, 0);
  const std::vector<double>* w = opt.weights;
  std::size_t first = 0;
  if (w) {
    first = draw_seed(*w, chosen, rng);  // proportional to w (all > 0)
  } else {
    first = std::min(n - 1, static_cast<std::size_t>(uniform01(rng()) * static_cast<double>(n)));
  }
  c.push_back(points[first]);
  nb.push_back(normals[first]);
  chosen[first] = 1;
  SeedColumns columns(e, S, n, K, opt.pair_budget);
  columns.add(c[0], nb[0]);
  std::vector<double>& best = S.best;
  best.resize(n);
  while (c.size() < K) {
    const std::size_t L = c.size();
    const auto [ta, da] = columns.on ? columns.scales(L) : scales(e, c, nb);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const tbb::blocked_range<std::size_t>& rg) {
      for (std::size_t i = rg.begin(); i != rg.end(); ++i) {
        if (chosen[i]) {
          best[i] = 0.0;
          continue;
        }
        double m = 0.0;
        if (!columns.on) {
          Bounds b;
          evaluate_point(e, i, c, nb, ta, da, b, &m);
        } else {
          m = columns.nearest(i, L, ta, da);
        }
        best[i] = w ? (*w)[i] * m * m : m * m;
      }
    });
    const std::size_t pick = draw_seed(best, chosen, rng);
    c.push_back(points[pick]);
    nb.push_back(normals[pick]);
    chosen[pick] = 1;
    if (c.size() < K) columns.add(c.back(), nb.back());
  }
}

// Lloyd's iterations with the assignment bounds they carry from one pass to the next.
// Per point: hD, a lower bound of min over the other centres of D (Hamerly, in the current
// units of eq. 5); and (Elkan, unless n K > pair_budget) per centre lower bounds of d and theta, kept
// as offsets SD = bound + MD[l] against the cumulative moves MD, MT of the centres, so that a
// centre move costs nothing per point: the bound now is SD - MD[l].
struct Lloyd {
  const Engine& e;
  const std::size_t n, K;
  const bool elkan;
  std::vector<Bounds>& bd;
  std::vector<char>& valid;
  std::vector<double>& SD;
  std::vector<double>& ST;
  std::vector<double> mvd, mvt;  // bound moves of each centre since the last pass
  std::vector<double> MD, MT;    // their running sums
  double ta_prev = 0.0, da_prev = 0.0;
  // This pass: the scales of eq. 5, the factor from the last pass's units, the top two moves.
  double ta = 0.0, da = 0.0, ratio = 1.0, first = 0.0, second = 0.0;
  std::size_t top = 0;

  Lloyd(const Engine& e, Scratch& S, std::size_t n, std::size_t K, std::size_t pair_budget)
      : e(e), n(n), K(K), elkan(n * K <= pair_budget), bd(S.bd), valid(S.valid), SD(S.SD), ST(S.ST),
        mvd(K, 0.0), mvt(K, 0.0), MD(K, 0.0), MT(K, 0.0) {
    bd.resize(n);
    valid.assign(n, 0);
    SD.resize(elkan ? n * K : 0), ST.resize(elkan ? n * K : 0);
  }

  void begin_pass(const std::vector<V>& c, const std::vector<V>& nb) {
    std::tie(ta, da) = scales(e, c, nb);
    // D in the new units >= ratio x D in the old ones (both terms are >= 0).
    ratio = 1.0;
    for (const auto& [now, before] : {std::pair(ta, ta_prev), std::pair(da, da_prev)})
      if (before > 0.0) ratio = std::min(ratio, now / before);
      else if (now > 0.0) ratio = 0.0;
    ratio *= 1.0 - 1e-12;
    // The largest move among the other centres: the top two moves decide it for every label.
    top = 0;
    for (std::size_t l = 1; l < K; ++l)
      if (ta * mvt[l] + da * mvd[l] > ta * mvt[top] + da * mvd[top]) top = l;
    second = 0.0;
    for (std::size_t l = 0; l < K; ++l)
      if (l != top) second = std::max(second, ta * mvt[l] + da * mvd[l]);
    first = ta * mvt[top] + da * mvd[top];
  }

  // Point i against every centre, its bounds refreshed.
  int full(std::size_t i, const std::vector<V>& c, const std::vector<V>& nb) {
    thread_local std::vector<double> ld, lt;
    ld.resize(K), lt.resize(K);
    const int a = evaluate_point(e, i, c, nb, ta, da, bd[i], nullptr, ld.data(), lt.data());
    double h = kFar;
    for (std::size_t l = 0; l < K; ++l) {
      if (l != static_cast<std::size_t>(a)) h = std::min(h, ta * lt[l] + da * ld[l]);
      if (elkan) SD[i * K + l] = ld[l] + MD[l], ST[i * K + l] = lt[l] + MT[l];
    }
    bd[i].hD = h;
    return a;
  }

  // Elkan: each other centre by its own bounds, re-evaluated where they overlap. True when the
  // own centre a (upper bound hi of D) stays strictly nearest.
  bool elkan_keeps(std::size_t i, std::size_t a, double hi, const std::vector<V>& c, const std::vector<V>& nb) {
    double* sd = SD.data() + i * K;
    double* st = ST.data() + i * K;
    double h = kFar;
    bool keep = true;
    for (std::size_t l = 0; l < K && keep; ++l) {
      if (l == a) continue;
      double lo = ta * std::max(0.0, st[l] - MT[l]) + da * std::max(0.0, sd[l] - MD[l]);
      if (!(hi < lo * kShrink)) {
        const double dl = e.w.dist(i, c[l]), tl = e.track ? angle_lo(chord(e.w.cosine(i, nb[l]))) : 0.0;
        sd[l] = dl + MD[l], st[l] = tl + MT[l];
        lo = ta * tl + da * dl;
        keep = hi < lo * kShrink;
      }
      h = std::min(h, lo);
    }
    if (keep) bd[i].hD = h;
    return keep;
  }

  // The assignment step (eq. 5) for point i labelled a: the label kept when the bounds prove it.
  int assign_point(std::size_t i, int label, const std::vector<V>& c, const std::vector<V>& nb) {
    if (!valid[i]) {
      valid[i] = 1;
      return full(i, c, nb);
    }
    Bounds& b = bd[i];
    const std::size_t a = static_cast<std::size_t>(label);
    b.ud += mvd[a], b.ut += mvt[a];
    b.hD = std::max(0.0, b.hD * ratio - (a == top ? second : first) * kGrow);
    double hi = ta * b.ut + da * b.ud;
    if (hi < b.hD * kShrink) return label;  // Hamerly: no other centre can be as near
    b.ud = e.w.dist(i, c[a]);
    if (e.track) b.ut = angle_hi(chord(e.w.cosine(i, nb[a])));
    hi = ta * b.ut + da * b.ud;
    if (hi < b.hD * kShrink) return label;
    if (!elkan) return full(i, c, nb);
    if (elkan_keeps(i, a, hi, c, nb)) return label;
    return full(i, c, nb);
  }

  void assign(const std::vector<V>& c, const std::vector<V>& nb, std::vector<int>& labels) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const tbb::blocked_range<std::size_t>& rg) {
      for (std::size_t i = rg.begin(); i != rg.end(); ++i) labels[i] = assign_point(i, labels[i], c, nb);
    });
    ta_prev = ta, da_prev = da;
  }

  // Empty clusters: re-seed with the farthest point (largest D to its own centre), one at a
  // time. A re-seeded point is alone in its new cluster, so it is never picked again and
  // dmin (its D to its old centre) is never read for it. cnt: the cluster sizes, kept current.
  void reseed(const std::vector<V>& c, const std::vector<V>& nb, std::vector<int>& labels, std::vector<long>& cnt,
              std::vector<double>& dmin) {
    std::fill(cnt.begin(), cnt.end(), 0);
    for (std::size_t i = 0; i < n; ++i) ++cnt[labels[i]];
    if (std::find(cnt.begin(), cnt.end(), 0L) != cnt.end()) {
      dmin.resize(n);
      tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
        const std::size_t a = static_cast<std::size_t>(labels[i]);
        const double t = e.track ? std::acos(e.w.cosine(i, nb[a])) : 0.0;
        dmin[i] = ta * t + da * e.w.dist(i, c[a]);  // eq. 5
      });
    }
    for (std::size_t l = 0; l < K; ++l) {
      if (cnt[l] > 0) continue;
      std::size_t far = n;
      double fd = -1.0;
      for (std::size_t i = 0; i < n; ++i) {
        const int li = labels[i];
        if (cnt[li] <= 1) continue;  // do not empty another cluster
        if (dmin[i] > fd) fd = dmin[i], far = i;
      }
      if (far == n) continue;
      --cnt[labels[far]];
      ++cnt[l];
      labels[far] = static_cast<int>(l);
      valid[far] = 0;
    }
  }

  // The update step (eq. 6): centres and normals from the clusters, the bound moves they cause.
  // Returns the largest move of a centre or normal.
  double update(const std::vector<V>& points, const std::vector<V>& normals, NormalMode mode,
                const std::vector<double>* weights, const std::vector<int>& labels, std::vector<long>& cnt,
                std::vector<V>& c, std::vector<V>& nb) {
    std::vector<V> psum(K, V::Zero()), nsum(K, V::Zero());
    std::vector<Eigen::Matrix3d> outer(K, Eigen::Matrix3d::Zero());
    std::vector<double> wsum(K, 0.0);
    std::fill(cnt.begin(), cnt.end(), 0);
    for (std::size_t i = 0; i < n; ++i) {  // eq. 6, with weights (1 x v is exact: unweighted bits)
      const int l = labels[i];
      const double w = weights ? (*weights)[i] : 1.0;
      psum[l] += w * points[i];
      nsum[l] += w * normals[i];
      if (mode == NormalMode::unoriented) outer[l] += w * normals[i] * normals[i].transpose();
      wsum[l] += w;
      ++cnt[l];
    }
    double move = 0.0;
    for (std::size_t l = 0; l < K; ++l) {
      mvd[l] = mvt[l] = 0.0;
      if (cnt[l] == 0) continue;
      const V pc = psum[l] / wsum[l];
      const V nc = kmeans_update_normal(outer[l], nsum[l], mode, nb[l]);
      move = std::max({move, (pc - c[l]).norm(), (nc - nb[l]).norm()});
      if (pc != c[l]) mvd[l] = (pc - c[l]).norm() * (1.0 + 1e-12) + e.deps;
      if (e.track && nc != nb[l]) {
        double s = (nc - nb[l]).norm();
        if (mode == NormalMode::unoriented) s = std::min(s, (nc + nb[l]).norm());
        mvt[l] = angle_hi(std::min(2.0, s)) + 2.0 * e.eps;
      }
      c[l] = pc;
      nb[l] = nc;
      MD[l] += mvd[l], MT[l] += mvt[l];
    }
    return move;
  }
};

}  // namespace

KMeansResult normal_kmeans(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                           const KMeansOptions& opt) {
  check_arguments(points, normals, opt);
  const std::size_t n = points.size();
  const std::size_t K = static_cast<std::size_t>(opt.k);
  ScratchLease lease;
  Scratch& S = *lease.s;
  if (!S.engine || !S.engine->same(points, normals, opt.normals))
    S.engine = std::make_unique<Engine>(points, normals, opt.normals);
  Engine& e = *S.engine;
  e.alpha = opt.alpha;
  e.track = opt.alpha > 0.0;
  KMeansResult r;

  std::vector<Eigen::Vector3d> c, nb;
  init_centres(e, S, points, normals, opt, K, c, nb);

  r.labels.assign(n, -1);
  std::vector<long> cnt(K);
  Lloyd lloyd(e, S, n, K, opt.pair_budget);
  r.status = KMeansResult::Status::iteration_cap;
  for (int it = 0; it < std::max(1, opt.max_iterations); ++it) {
    r.iterations = it + 1;
    S.previous = r.labels;
    lloyd.begin_pass(c, nb);
    lloyd.assign(c, nb, r.labels);
    lloyd.reseed(c, nb, r.labels, cnt, S.dmin);
    // Compared after re-seeding, so a re-seed that repeats itself counts as stable.
    const bool changed = r.labels != S.previous;
    const double move = lloyd.update(points, normals, opt.normals, opt.weights, r.labels, cnt, c, nb);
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

std::vector<double> mesh_vertex_areas(const std::vector<Eigen::Vector3d>& points,
                                      const std::vector<std::array<int, 3>>& faces) {
  std::vector<double> a(points.size(), 0.0);
  for (const auto& f : faces) {
    for (const int v : f)
      if (v < 0 || static_cast<std::size_t>(v) >= points.size())
        throw std::invalid_argument("mesh_vertex_areas: face index " + std::to_string(v) + " out of range");
    const double third = (points[f[1]] - points[f[0]]).cross(points[f[2]] - points[f[0]]).norm() / 6.0;
    for (const int v : f) a[v] += third;
  }
  double least = 0.0;
  for (const double x : a)
    if (x > 0.0 && (least == 0.0 || x < least)) least = x;
  for (double& x : a)
    if (!(x > 0.0)) x = least > 0.0 ? least : 1.0;
  return a;
}

}  // namespace fg

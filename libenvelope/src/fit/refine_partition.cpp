// Lloyd on volume: the partition refined against the envelope itself, not against
// k-means' distances (eq. 5). See fit_common.hpp for the contract.
//   assign: every element (a point, its cover hexagon, or a mesh triangle) moves to the
//           super-ellipsoid in which its largest level (over the element's points) is smallest,
//           among those that already hold it with the fit's margin (its own one always does). A
//           super-ellipsoid therefore only receives elements it already encloses, so its current shape stays
//           feasible;
//   refit:  every cluster whose set changed is refitted from its current shape (warm start,
//           fit_superellipsoid's warm_start_only), which can only shrink it.
// So the total volume never grows and every element is inside its owner at every step. A move
// that would leave a cluster degenerate (fewer than 4 points or flat) is undone.
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

#include "fit_common.hpp"

namespace fg::detail {

namespace {

// Largest level of element e's points in se.
double element_level(const SuperEllipsoid& se, const ElementSets& el, std::size_t e) {
  double m = 0.0;
  for (int j = el.start[e]; j < el.start[e + 1]; ++j) m = std::max(m, se.level(el.pool[el.index[j]]));
  return m;
}

// element_level(se, el, e) <= tau, the same answer, each point's level computed only where its
// bounds (LevelBounds of se) do not decide it.
bool element_at_most(const LevelBounds& lb, const ElementSets& el, std::size_t e, double tau) {
  if (!(tau >= 0.0)) return element_level(lb.shape(), el, e) <= tau;
  for (int j = el.start[e]; j < el.start[e + 1]; ++j)
    if (!lb.at_most(el.pool[el.index[j]], tau)) return false;
  return true;
}

// A lower bound of element_level(se, el, e) (0 when the bounds are not usable).
double element_level_lo(const LevelBounds& lb, const ElementSets& el, std::size_t e) {
  double m = 0.0;
  if (!lb.usable()) return m;
  for (int j = el.start[e]; j < el.start[e + 1]; ++j) {
    double lo, hi;
    lb.bounds(el.pool[el.index[j]], lo, hi);
    m = std::max(m, lo);  // a NaN bound is ignored, as a NaN level is by element_level
  }
  return m;
}

// False when some point of element e lies outside the ball of radius |semi-axes| x sqrt(tau)
// about se's centre: then its level in se exceeds tau (tau >= 1, n >= 1: |q| > |s| sqrt(tau)
// puts one |q_j| above s_j tau^(1/2n)), so element_level(se, el, e) > tau without computing it.
bool may_be_within(const SuperEllipsoid& se, const ElementSets& el, std::size_t e, double tau) {
  const double r2 = se.semi_axes.squaredNorm() * std::max(1.0, tau) * (1.0 + 1e-9);
  for (int j = el.start[e]; j < el.start[e + 1]; ++j)
    if ((el.pool[el.index[j]] - se.center).squaredNorm() > r2) return false;
  return true;
}

// The points of cluster k's elements, each pool point once (in element order).
std::vector<Eigen::Vector3d> owned_points(const ElementSets& el, const std::vector<int>& owner, int k,
                                          std::vector<int>& mark) {
  std::vector<Eigen::Vector3d> P;
  thread_local std::vector<std::size_t> mine;
  mine.clear();
  for (std::size_t e = 0; e < owner.size(); ++e)
    if (owner[e] == k) mine.push_back(e);
  P.reserve(mine.size());
  for (const std::size_t e : mine)
    for (int j = el.start[e]; j < el.start[e + 1]; ++j) {
      const int p = el.index[j];
      if (mark[p] != k) mark[p] = k, P.push_back(el.pool[p]);
    }
  for (const std::size_t e : mine)  // reset the marks this call set
    for (int j = el.start[e]; j < el.start[e + 1]; ++j) mark[el.index[j]] = -1;
  return P;
}

// One assignment step; returns the number of elements moved.
long assign_step(const ElementSets& el, const std::vector<SuperEllipsoid>& shapes, double keep_level,
                 std::vector<int>& owner) {
  const std::size_t E = owner.size(), K = shapes.size();
  std::vector<int> next(owner);
  std::vector<LevelBounds> lb;
  for (const auto& s : shapes) lb.emplace_back(s);
  tbb::parallel_for(std::size_t(0), E, [&](std::size_t e) {
    const int a = owner[e];
    double best = element_level(shapes[a], el, e);
    for (std::size_t k = 0; k < K; ++k) {
      if (static_cast<int>(k) == a || !may_be_within(shapes[k], el, e, 1.0)) continue;
      // Taken only when l <= keep_level and l < best: a lower bound above either rules it out.
      const double lo = element_level_lo(lb[k], el, e);
      if (lo > keep_level || lo >= best) continue;
      const double l = element_level(shapes[k], el, e);
      if (l <= keep_level && l < best) best = l, next[e] = static_cast<int>(k);
    }
  });
  long moved = 0;
  for (std::size_t e = 0; e < E; ++e) moved += next[e] != owner[e];
  owner.swap(next);
  return moved;
}

}  // namespace

namespace {

// Lloyd rounds (assign, then warm refit of the changed clusters) until nothing moves, a round
// gains less than min_gain (a fraction of the total volume), or `iterations` rounds; adds to st.
void lloyd_rounds(const ElementSets& el, std::vector<int>& owner, std::vector<SuperEllipsoid>& shapes,
                  const std::vector<Eigen::Vector3d>& cluster_normals, const FitOptions& fit, int iterations,
                  bool parallel, double min_gain, std::vector<int>& mark, RefineStats& st) {
  const int K = static_cast<int>(shapes.size());
  double total = 0.0;
  for (const auto& s : shapes) total += s.volume();
  const double keep_level = 1.0 - fit.level_margin;
  for (int it = 0; it < iterations; ++it) {
    std::vector<int> before = owner;
    if (assign_step(el, shapes, keep_level, owner) == 0) break;
    // Undo the moves out of a cluster that would become degenerate.
    std::vector<std::vector<Eigen::Vector3d>> sets(K);
    for (int k = 0; k < K; ++k) {
      sets[k] = owned_points(el, owner, k, mark);
      if (sets[k].size() >= 4 && spans_plane(sets[k])) continue;
      for (std::size_t e = 0; e < owner.size(); ++e)
        if (before[e] == k) owner[e] = k;
    }
    for (int k = 0; k < K; ++k) sets[k] = owned_points(el, owner, k, mark);
    std::vector<char> changed(K, 0);
    long moved = 0;
    for (std::size_t e = 0; e < owner.size(); ++e)
      if (owner[e] != before[e]) changed[owner[e]] = changed[before[e]] = 1, ++moved;
    if (moved == 0) break;
    st.moved += moved;
    std::vector<SuperEllipsoid> next = shapes;
    auto refit = [&](std::size_t k) {
      if (!changed[k]) return;
      FitOptions fo = fit;
      fo.method = FitMethod::optimal;
      fo.warm_start = &shapes[k];
      fo.warm_start_only = true;
      const FitResult r = fit_superellipsoid(sets[k], cluster_normals[k], sets[k], fo);
      if (r.status == FitResult::Status::ok && r.shape.volume() <= shapes[k].volume()) next[k] = r.shape;
    };
    if (parallel)
      tbb::parallel_for(std::size_t(0), static_cast<std::size_t>(K), refit);
    else
      for (int k = 0; k < K; ++k) refit(static_cast<std::size_t>(k));
    shapes.swap(next);
    double now = 0.0;
    for (const auto& s : shapes) now += s.volume();
    st.volumes.push_back(now);
    ++st.iterations;
    if (now > total * (1.0 - min_gain)) break;  // converged: less than min_gain gained
    total = now;
  }
}

// The centroid of element e's points.
Eigen::Vector3d element_centroid(const ElementSets& el, std::size_t e) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int j = el.start[e]; j < el.start[e + 1]; ++j) c += el.pool[el.index[j]];
  return c / static_cast<double>(el.start[e + 1] - el.start[e]);
}

// A cold optimal fit of a set (its samples = its enclosure set), or nothing when the set is
// degenerate or the fit cannot enclose it.
bool fit_set(const std::vector<Eigen::Vector3d>& P, const Eigen::Vector3d& normal, const FitOptions& fit,
             SuperEllipsoid& out) {
  if (P.size() < 4 || !spans_plane(P)) return false;
  FitOptions fo = fit;
  fo.method = FitMethod::optimal;
  fo.warm_start = nullptr;
  fo.warm_start_only = false;
  const FitResult r = fit_superellipsoid(P, normal, P, fo);
  if (r.status != FitResult::Status::ok || r.max_level > 1.0 - fit.level_margin) return false;
  out = r.shape;
  return true;
}

// Marks in `halves` (a copy of owner) the second half of cluster w's elements as -2: those past
// the median of their centroids along the principal axis of the centroids (ties by index).
// False when w has fewer than two elements.
bool split_at_median(const ElementSets& el, const std::vector<int>& owner, int w, std::vector<int>& halves) {
  std::vector<std::size_t> we;
  std::vector<Eigen::Vector3d> cen;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t e = 0; e < owner.size(); ++e)
    if (owner[e] == w) we.push_back(e), cen.push_back(element_centroid(el, e)), mean += cen.back();
  if (we.size() < 2) return false;
  mean /= static_cast<double>(we.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& c : cen) C += (c - mean) * (c - mean).transpose();
  const Eigen::Vector3d axis = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(C).eigenvectors().col(2);
  std::vector<std::size_t> order(we.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return (cen[a] - mean).dot(axis) < (cen[b] - mean).dot(axis);
  });
  halves = owner;
  for (std::size_t i = order.size() / 2; i < order.size(); ++i) halves[we[order[i]]] = -2;
  return true;
}

// One merge-split move (split the worst cluster and merge the best pair), K kept:
// the cluster of largest volume w is split in two at the median of its elements' centroids along
// their principal axis, and a pair (i, j) of the other clusters is merged into slot i, so that
// the second half of w takes slot j. The halves and every pair's union get cold optimal fits (in
// parallel), and the pair of largest gain is taken when the move lowers the total volume by more
// than min_gain of it. Every element stays inside its (new) owner: each fit encloses its whole set with
// the fit's margin, checked again per element before the move is taken. Returns whether a move
// was taken.
bool merge_split(const ElementSets& el, std::vector<int>& owner, std::vector<SuperEllipsoid>& shapes,
                 std::vector<Eigen::Vector3d>& normals, const FitOptions& fit, bool parallel, double min_gain,
                 std::vector<int>& mark) {
  const int K = static_cast<int>(shapes.size());
  if (K < 3) return false;
  int w = 0;
  for (int k = 1; k < K; ++k)
    if (shapes[k].volume() > shapes[w].volume()) w = k;
  // w's elements split at the median along the principal axis: w keeps the first half, the
  // pair's freed slot takes the second (-2 in halves).
  std::vector<int> halves;
  if (!split_at_median(el, owner, w, halves)) return false;
  SuperEllipsoid split[2];
  {
    std::vector<int> m0(mark), m1(mark), tmp(halves);
    for (int& o : tmp) o = o == -2 ? K : o;  // the second half under a temporary slot K
    std::vector<Eigen::Vector3d> P0 = owned_points(el, tmp, w, m0), P1 = owned_points(el, tmp, K, m1);
    char ok[2] = {0, 0};
    auto one = [&](std::size_t t) { ok[t] = fit_set(t == 0 ? P0 : P1, normals[w], fit, split[t]); };
    if (parallel)
      tbb::parallel_for(std::size_t(0), std::size_t(2), one);
    else
      for (std::size_t t = 0; t < 2; ++t) one(t);
    if (!ok[0] || !ok[1]) return false;
  }
  // Every pair of the other clusters, merged (cold optimal fits, in parallel).
  std::vector<std::pair<int, int>> cand;
  for (int i = 0; i < K; ++i)
    for (int j = i + 1; j < K; ++j)
      if (i != w && j != w) cand.push_back({i, j});
  const std::size_t nc = cand.size();
  std::vector<SuperEllipsoid> merged(nc);
  std::vector<Eigen::Vector3d> mnormal(nc);
  std::vector<char> mok(nc, 0);
  auto merge_one = [&](std::size_t c) {
    const int i = cand[c].first, j = cand[c].second;
    std::vector<int> next(owner), m(mark);
    long ni = 0, nj = 0;
    for (std::size_t e = 0; e < owner.size(); ++e) {
      ni += owner[e] == i, nj += owner[e] == j;
      if (owner[e] == j) next[e] = i;
    }
    // The merged cluster's normal: the element-weighted mean of the two (eq. 6's mean), else i's.
    Eigen::Vector3d nm = static_cast<double>(ni) * normals[i] + static_cast<double>(nj) * normals[j];
    nm = nm.norm() > 1e-9 * static_cast<double>(ni + nj) ? Eigen::Vector3d(nm.normalized()) : normals[i];
    mnormal[c] = nm;
    mok[c] = fit_set(owned_points(el, next, i, m), nm, fit, merged[c]);
  };
  if (parallel)
    tbb::parallel_for(std::size_t(0), nc, merge_one);
  else
    for (std::size_t c = 0; c < nc; ++c) merge_one(c);
  // The pair of largest gain (first in pair order on ties), if it gains more than min_gain.
  double total = 0.0;
  for (const auto& sh : shapes) total += sh.volume();
  const double keep_level = 1.0 - fit.level_margin;
  long best = -1;
  double best_gain = min_gain * total;
  for (std::size_t c = 0; c < nc; ++c) {
    if (!mok[c]) continue;
    const int i = cand[c].first, j = cand[c].second;
    const double gain = shapes[i].volume() + shapes[j].volume() + shapes[w].volume() -
                        (merged[c].volume() + split[0].volume() + split[1].volume());
    if (gain > best_gain) best_gain = gain, best = static_cast<long>(c);
  }
  if (best < 0) return false;
  const int i = cand[best].first, j = cand[best].second;
  std::vector<int> next(owner);
  for (std::size_t e = 0; e < owner.size(); ++e) {
    if (owner[e] == j) next[e] = i;
    if (halves[e] == -2) next[e] = j;
  }
  const int slot[3] = {i, w, j};
  const SuperEllipsoid* fitted[3] = {&merged[best], &split[0], &split[1]};
  const LevelBounds lbs[3] = {LevelBounds(*fitted[0]), LevelBounds(*fitted[1]), LevelBounds(*fitted[2])};
  for (std::size_t e = 0; e < next.size(); ++e)  // every element of the three inside its new owner
    for (int t = 0; t < 3; ++t)
      if (next[e] == slot[t] && !element_at_most(lbs[t], el, e, keep_level)) return false;
  owner.swap(next);
  for (int t = 0; t < 3; ++t) shapes[slot[t]] = *fitted[t];
  normals[i] = mnormal[best];
  normals[j] = normals[w];
  return true;
}

// A warm refit of set P from `from` (its pose; semi-axes first grown until it holds P with the
// margin, so that the warm start is feasible and the result no larger than it).
bool warm_fit(const std::vector<Eigen::Vector3d>& P, const Eigen::Vector3d& normal, const SuperEllipsoid& from,
              const FitOptions& fit, SuperEllipsoid& out) {
  if (P.size() < 4 || !spans_plane(P)) return false;
  SuperEllipsoid start = from;
  const double target = 1.0 - fit.level_margin;
  double level = max_level(start, P);
  if (level > target) {
    start.semi_axes *= std::pow(level / target, 0.5 / start.exponent) * (1.0 + 1e-12);
    level = max_level(start, P);
  }
  FitOptions fo = fit;
  fo.method = FitMethod::optimal;
  fo.warm_start = &start;
  fo.warm_start_only = true;
  fo.warm_start_level = level;
  const FitResult r = fit_superellipsoid(P, normal, P, fo);
  const bool start_ok = level <= target;
  if (r.status == FitResult::Status::ok && r.max_level <= target && (!start_ok || r.shape.volume() <= start.volume()))
    out = r.shape;
  else if (start_ok)
    out = start;
  else
    return false;
  return true;
}

// A boundary-shift candidate: the elements of cluster i whose level in j is at most tau move to
// j; si, sj are the two warm refits when ok, gain = the volume the pair loses.
struct ShiftCand {
  int i = 0, j = 0;
  double tau = 0.0;
  bool ok = false;
  SuperEllipsoid si, sj;
  double gain = 0.0;
};

// The state and screens of the last shift_boundaries call. A candidate's screen is a
// deterministic function of its two clusters' elements, shapes and normals (and the fixed
// options), so a pair whose two clusters are unchanged since is not screened again: the reused
// result is the same to the bit.
struct ShiftMemo {
  bool valid = false;
  std::vector<int> owner;
  std::vector<SuperEllipsoid> shapes;
  std::vector<Eigen::Vector3d> normals;
  std::vector<ShiftCand> cand;
  long screened = 0, reused = 0;  // candidates screened / taken from the memo or the narrower band
};

bool same_shape(const SuperEllipsoid& a, const SuperEllipsoid& b) {
  return a.center == b.center && a.rotation == b.rotation && a.semi_axes == b.semi_axes && a.exponent == b.exponent;
}

// Per cluster: 1 when its elements, shape and normal are those of the memo's call.
std::vector<char> unchanged_clusters(const ShiftMemo& memo, const std::vector<int>& owner,
                                     const std::vector<SuperEllipsoid>& shapes,
                                     const std::vector<Eigen::Vector3d>& normals) {
  const std::size_t K = shapes.size();
  std::vector<char> same(K, 0);
  if (!memo.valid || memo.shapes.size() != K) return same;
  for (std::size_t k = 0; k < K; ++k) same[k] = same_shape(shapes[k], memo.shapes[k]) && normals[k] == memo.normals[k];
  for (std::size_t e = 0; e < owner.size(); ++e)
    if (owner[e] != memo.owner[e]) same[owner[e]] = same[memo.owner[e]] = 0;
  return same;
}

// Screens the candidates of the ordered pair (i, j) in both bands (cd[0]: 1.1, cd[1]: 1.5) with
// warm refits of a third of the budget. The wider band moving the same elements (its set holds
// the narrower one's, so equal counts mean equal sets) is the same candidate.
void screen_pair(const ElementSets& el, const std::vector<int>& owner, const std::vector<SuperEllipsoid>& shapes,
                 const std::vector<Eigen::Vector3d>& normals, const FitOptions& screen, const std::vector<int>& mark,
                 ShiftCand* cd, long& screened) {
  long moved[2] = {0, 0}, left[2] = {0, 0};
  const LevelBounds lbj(shapes[cd[0].j]);  // both bands' neighbour (the same pair)
  for (std::size_t e = 0; e < owner.size(); ++e)
    if (owner[e] == cd[0].i)
      for (int b = 0; b < 2; ++b) {
        const bool in = may_be_within(shapes[cd[b].j], el, e, cd[b].tau) &&
                        element_at_most(lbj, el, e, cd[b].tau);
        ++(in ? moved[b] : left[b]);
      }
  for (int b = 0; b < 2; ++b) {
    ShiftCand& c = cd[b];
    if (b == 1 && moved[1] == moved[0]) {
      const double tau = c.tau;
      c = cd[0], c.tau = tau;
      return;
    }
    if (moved[b] == 0 || left[b] == 0) continue;
    ++screened;
    std::vector<int> next(owner), m(mark);
    for (std::size_t e = 0; e < owner.size(); ++e)
      if (owner[e] == c.i && may_be_within(shapes[c.j], el, e, c.tau) && element_at_most(lbj, el, e, c.tau))
        next[e] = c.j;
    SuperEllipsoid a, s;
    if (!warm_fit(owned_points(el, next, c.i, m), normals[c.i], shapes[c.i], screen, a)) continue;
    if (!warm_fit(owned_points(el, next, c.j, m), normals[c.j], shapes[c.j], screen, s)) continue;
    c.si = a, c.sj = s, c.ok = true;
    c.gain = shapes[c.i].volume() + shapes[c.j].volume() - a.volume() - s.volume();
  }
}

// Every ordered pair's candidates screened (in parallel, one slot each), pairs of two unchanged
// clusters taken from the memo; the memo then holds this call's state and screens.
std::vector<ShiftCand> screen_shifts(const ElementSets& el, const std::vector<int>& owner,
                                     const std::vector<SuperEllipsoid>& shapes,
                                     const std::vector<Eigen::Vector3d>& normals, const FitOptions& screen,
                                     bool parallel, const std::vector<int>& mark, ShiftMemo& memo) {
  const int K = static_cast<int>(shapes.size());
  static constexpr double kBands[] = {1.1, 1.5};  // a band of 3.0 was never the best
  std::vector<ShiftCand> cand;
  for (int i = 0; i < K; ++i)
    for (int j = 0; j < K; ++j)
      if (i != j)
        for (double tau : kBands) {
          ShiftCand c;
          c.i = i, c.j = j, c.tau = tau;
          cand.push_back(c);
        }
  const std::vector<char> same = unchanged_clusters(memo, owner, shapes, normals);
  std::vector<long> screened(cand.size() / 2, 0);
  auto one = [&](std::size_t p) {
    ShiftCand* cd = &cand[2 * p];
    if (same[cd[0].i] && same[cd[0].j]) {
      cd[0] = memo.cand[2 * p], cd[1] = memo.cand[2 * p + 1];
      return;
    }
    screen_pair(el, owner, shapes, normals, screen, mark, cd, screened[p]);
  };
  if (parallel)
    tbb::parallel_for(std::size_t(0), screened.size(), one);
  else
    for (std::size_t p = 0; p < screened.size(); ++p) one(p);
  for (const long n : screened) memo.screened += n;
  memo.reused += static_cast<long>(cand.size());
  for (const long n : screened) memo.reused -= n;
  memo.valid = true, memo.owner = owner, memo.shapes = shapes, memo.normals = normals, memo.cand = cand;
  return cand;
}

// One boundary shift (reassign boundary elements to the neighbouring super-ellipsoid whose
// volume grows least): for every ordered pair (i, j) and each band tau, the elements of i
// whose level in j is at most tau (those just outside j, and any inside it) move to j; i is
// refitted warm (a subset: its shape stays feasible, it can only shrink) and j warm from its shape
// grown to hold them. The candidate of largest gain is taken when i's and j's volumes together
// fall by more than min_gain of the total. Lloyd's zero-growth moves cannot make these: j must grow.
bool shift_boundaries(const ElementSets& el, std::vector<int>& owner, std::vector<SuperEllipsoid>& shapes,
                      const std::vector<Eigen::Vector3d>& normals, const FitOptions& fit, bool parallel,
                      double min_gain, const std::vector<int>& mark, ShiftMemo& memo) {
  // Candidates are screened with a third of the fit's evaluations per search step; the one taken
  // is refitted with the full budget, and taken only if it still gains.
  // The neighbour j must turn to take the shifted elements and i to shrink around what is left:
  // their warm searches run to steps of at most 1e-4 (a search stopped at 0.1% steps takes no
  // shift on rotor37_blade where this takes 3, docs/envelope.md).
  FitOptions full = fit;
  full.step_tolerance = std::min(fit.step_tolerance, 1e-4);
  FitOptions screen = full;
  screen.evaluations = std::max(5, fit.evaluations / 3);
  std::vector<ShiftCand> cand = screen_shifts(el, owner, shapes, normals, screen, parallel, mark, memo);
  double total = 0.0;
  for (const auto& sh : shapes) total += sh.volume();
  long best = -1;
  double best_gain = min_gain * total;
  for (std::size_t c = 0; c < cand.size(); ++c)
    if (cand[c].ok && cand[c].gain > best_gain) best_gain = cand[c].gain, best = static_cast<long>(c);
  if (best < 0) return false;
  ShiftCand& cd = cand[best];
  const LevelBounds lbj(shapes[cd.j]);
  const auto within = [&](std::size_t e) {
    return may_be_within(shapes[cd.j], el, e, cd.tau) && element_at_most(lbj, el, e, cd.tau);
  };
  std::vector<int> next(owner);
  for (std::size_t e = 0; e < owner.size(); ++e)
    if (owner[e] == cd.i && within(e)) next[e] = cd.j;
  {  // the full-budget refit of the two, from the screened shapes (each feasible: one more seed),
     // side by side (independent: each its own set, start and marks)
    SuperEllipsoid a, b;
    bool fit_a = false, fit_b = false;
    const auto refit_i = [&] {
      std::vector<int> m(mark);
      fit_a = warm_fit(owned_points(el, next, cd.i, m), normals[cd.i], cd.si, full, a);
    };
    const auto refit_j = [&] {
      std::vector<int> m(mark);
      fit_b = warm_fit(owned_points(el, next, cd.j, m), normals[cd.j], cd.sj, full, b);
    };
    if (parallel)
      tbb::parallel_invoke(refit_i, refit_j);
    else
      refit_i(), refit_j();
    if (fit_a && a.volume() < cd.si.volume()) cd.si = a;
    if (fit_b && b.volume() < cd.sj.volume()) cd.sj = b;
    if (!(shapes[cd.i].volume() + shapes[cd.j].volume() - cd.si.volume() - cd.sj.volume() > min_gain * total))
      return false;
  }
  const double keep_level = 1.0 - fit.level_margin;
  const LevelBounds lbi(cd.si), lbs(cd.sj);
  for (std::size_t e = 0; e < next.size(); ++e)  // every element of the two inside its new owner
    if ((next[e] == cd.i && !element_at_most(lbi, el, e, keep_level)) ||
        (next[e] == cd.j && !element_at_most(lbs, el, e, keep_level)))
      return false;
  owner.swap(next);
  shapes[cd.i] = cd.si;
  shapes[cd.j] = cd.sj;
  return true;
}

}  // namespace

RefineStats refine_partition(const ElementSets& el, std::vector<int>& owner,
                             std::vector<SuperEllipsoid>& shapes,
                             const std::vector<Eigen::Vector3d>& cluster_normals, const FitOptions& fit,
                             int iterations, bool parallel, int merge_split_moves, int shift_moves,
                             double min_gain) {
  RefineStats st;
  const auto total_volume = [&] {
    double v = 0.0;
    for (const auto& s : shapes) v += s.volume();
    return v;
  };
  st.volumes.push_back(total_volume());
  std::vector<int> mark(el.pool.size(), -1);
  std::vector<Eigen::Vector3d> normals = cluster_normals;
  lloyd_rounds(el, owner, shapes, normals, fit, iterations, parallel, min_gain, mark, st);
  // Each kind of move, at most its count, each taken move followed by Lloyd rounds again.
  const auto moves = [&](int count, int& taken, auto&& move) {
    for (int m = 0; m < count; ++m) {
      if (!move()) break;
      ++taken;
      st.volumes.push_back(total_volume());
      lloyd_rounds(el, owner, shapes, normals, fit, iterations, parallel, min_gain, mark, st);
    }
  };
  ShiftMemo memo;
  moves(shift_moves, st.shifts,
        [&] { return shift_boundaries(el, owner, shapes, normals, fit, parallel, min_gain, mark, memo); });
  st.shift_screens = memo.screened, st.shift_screens_reused = memo.reused;
  moves(merge_split_moves, st.merge_splits,
        [&] { return merge_split(el, owner, shapes, normals, fit, parallel, min_gain, mark); });
  return st;
}

}  // namespace fg::detail

// Lloyd on volume (issue 14): the partition refined against the envelope itself, not against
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

// The points of cluster k's elements, each pool point once (in element order).
std::vector<Eigen::Vector3d> owned_points(const ElementSets& el, const std::vector<int>& owner, int k,
                                          std::vector<int>& mark) {
  std::vector<Eigen::Vector3d> P;
  for (std::size_t e = 0; e < owner.size(); ++e) {
    if (owner[e] != k) continue;
    for (int j = el.start[e]; j < el.start[e + 1]; ++j) {
      const int p = el.index[j];
      if (mark[p] != k) mark[p] = k, P.push_back(el.pool[p]);
    }
  }
  for (std::size_t e = 0; e < owner.size(); ++e)  // reset the marks this call set
    if (owner[e] == k)
      for (int j = el.start[e]; j < el.start[e + 1]; ++j) mark[el.index[j]] = -1;
  return P;
}

// One assignment step; returns the number of elements moved.
long assign_step(const ElementSets& el, const std::vector<SuperEllipsoid>& shapes, double keep_level,
                 std::vector<int>& owner) {
  const std::size_t E = owner.size(), K = shapes.size();
  std::vector<int> next(owner);
  tbb::parallel_for(std::size_t(0), E, [&](std::size_t e) {
    const int a = owner[e];
    double best = element_level(shapes[a], el, e);
    for (std::size_t k = 0; k < K; ++k) {
      if (static_cast<int>(k) == a) continue;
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

RefineStats refine_partition(const ElementSets& el, std::vector<int>& owner,
                             std::vector<SuperEllipsoid>& shapes,
                             const std::vector<Eigen::Vector3d>& cluster_normals, const FitOptions& fit,
                             int iterations, bool parallel) {
  RefineStats st;
  const int K = static_cast<int>(shapes.size());
  double total = 0.0;
  for (const auto& s : shapes) total += s.volume();
  st.volumes.push_back(total);
  std::vector<int> mark(el.pool.size(), -1);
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
    if (now > total * (1.0 - 1e-4)) break;  // converged: less than 0.01% gained
    total = now;
  }
  return st;
}

}  // namespace fg::detail

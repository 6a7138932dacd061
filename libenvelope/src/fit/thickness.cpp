#include "envelope/fit/thickness.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace fg {

namespace {

// The points in order of x (ties by index), to scan outward from a probe while |dx| can still
// matter: both searches below take the minimum of the same values as a scan over all points, so
// the order of the scan cannot change the result. Pruning is by dx^2 against a bound widened by
// 1e-9 relative (the computed squared distances are within a few ulps of the true ones).
struct ByX {
  std::vector<std::size_t> order, rank;
  std::vector<double> x;
  explicit ByX(const std::vector<Eigen::Vector3d>& P) : order(P.size()), rank(P.size()), x(P.size()) {
    for (std::size_t i = 0; i < P.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return P[a].x() < P[b].x() || (P[a].x() == P[b].x() && a < b);
    });
    for (std::size_t k = 0; k < order.size(); ++k) rank[order[k]] = k, x[k] = P[order[k]].x();
  }
  // Visits j in order of |x_j - x_i| (alternating sides) while dx^2 <= bound() * (1 + 1e-9).
  template <class Visit, class Bound>
  void scan(std::size_t i, Visit&& visit, Bound&& bound) const {
    const std::size_t r = rank[i], n = order.size();
    std::size_t lo = r, hi = r + 1;
    bool left = lo > 0, right = hi < n;
    while (left || right) {
      const double dl = left ? x[r] - x[lo - 1] : 0.0, dr = right ? x[hi] - x[r] : 0.0;
      const bool take_left = left && (!right || dl <= dr);
      const double dx = take_left ? dl : dr;
      if (dx * dx > bound() * (1.0 + 1e-9)) break;  // the other side is at least as far
      if (take_left) {
        visit(order[--lo]);
        left = lo > 0;
      } else {
        visit(order[hi++]);
        right = hi < n;
      }
    }
  }
};

}  // namespace

ThicknessResult measure_thickness(const std::vector<Eigen::Vector3d>& points,
                                  const std::vector<Eigen::Vector3d>& normals, const ThicknessOptions& opt) {
  const std::size_t n = points.size();
  if (n == 0 || normals.size() != n) throw std::invalid_argument("measure_thickness: empty cloud or normals missing");
  const std::size_t probes = std::min<std::size_t>(n, static_cast<std::size_t>(std::max(1, opt.max_probes)));
  const std::size_t stride = n / probes;
  const ByX byx(points);
  double radius = opt.ray_radius;
  if (!(radius > 0.0)) {
    std::vector<double> spacing(probes);
    tbb::parallel_for(std::size_t(0), probes, [&](std::size_t k) {  // one slot per probe
      const std::size_t i = k * stride;
      double best = std::numeric_limits<double>::infinity();
      byx.scan(
          i,
          [&](std::size_t j) {
            const double d2 = (points[j] - points[i]).squaredNorm();
            if (d2 > 0.0) best = std::min(best, d2);  // duplicates (shared edges) are not spacing
          },
          [&] { return best; });
      spacing[k] = best;
    });
    std::vector<double> nn;  // in probe order
    for (const double best : spacing)
      if (std::isfinite(best)) nn.push_back(std::sqrt(best));
    if (nn.empty()) return {};
    std::nth_element(nn.begin(), nn.begin() + static_cast<long>(nn.size() / 2), nn.end());
    radius = 2.0 * nn[nn.size() / 2];
  }
  std::vector<double> along_probe(probes);
  tbb::parallel_for(std::size_t(0), probes, [&](std::size_t k) {  // one slot per probe
    const std::size_t i = k * stride;
    const Eigen::Vector3d d = -normals[i];
    double best = std::numeric_limits<double>::infinity();
    // A hit j has along < best and a perpendicular offset <= radius: |p_j - p_i|^2 < best^2 + radius^2.
    byx.scan(
        i,
        [&](std::size_t j) {
          if (normals[j].dot(normals[i]) >= -0.5) return;
          const Eigen::Vector3d v = points[j] - points[i];
          const double along = v.dot(d);
          if (along <= 0.0) return;
          if ((v - along * d).squaredNorm() <= radius * radius) best = std::min(best, along);
        },
        [&] { return best * best + radius * radius; });
    along_probe[k] = best;
  });
  std::vector<double> depth;  // in probe order
  for (const double best : along_probe)
    if (std::isfinite(best)) depth.push_back(best);
  ThicknessResult r;
  r.hits = static_cast<int>(depth.size());
  if (depth.empty()) return r;
  std::nth_element(depth.begin(), depth.begin() + static_cast<long>(depth.size() / 2), depth.end());
  r.thickness = depth[depth.size() / 2];
  r.status = r.thickness > 0.0 ? ThicknessResult::Status::ok : ThicknessResult::Status::no_opposite_face;
  return r;
}

}  // namespace fg

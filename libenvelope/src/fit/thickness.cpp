#include "envelope/thickness.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace fg {

ThicknessResult measure_thickness(const std::vector<Eigen::Vector3d>& points,
                                  const std::vector<Eigen::Vector3d>& normals, const ThicknessOptions& opt) {
  const std::size_t n = points.size();
  if (n == 0 || normals.size() != n) throw std::invalid_argument("measure_thickness: empty cloud or normals missing");
  const std::size_t probes = std::min<std::size_t>(n, static_cast<std::size_t>(std::max(1, opt.max_probes)));
  const std::size_t stride = n / probes;
  double radius = opt.ray_radius;
  if (!(radius > 0.0)) {
    std::vector<double> nn;
    for (std::size_t k = 0; k < probes; ++k) {
      const std::size_t i = k * stride;
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j < n; ++j)
        if (j != i) {
          const double d2 = (points[j] - points[i]).squaredNorm();
          if (d2 > 0.0) best = std::min(best, d2);  // duplicates (shared edges) are not spacing
        }
      if (std::isfinite(best)) nn.push_back(std::sqrt(best));
    }
    if (nn.empty()) return {};
    std::nth_element(nn.begin(), nn.begin() + static_cast<long>(nn.size() / 2), nn.end());
    radius = 2.0 * nn[nn.size() / 2];
  }
  std::vector<double> depth;
  for (std::size_t k = 0; k < probes; ++k) {
    const std::size_t i = k * stride;
    const Eigen::Vector3d d = -normals[i];
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < n; ++j) {
      if (normals[j].dot(normals[i]) >= -0.5) continue;
      const Eigen::Vector3d v = points[j] - points[i];
      const double along = v.dot(d);
      if (along <= 0.0) continue;
      if ((v - along * d).squaredNorm() <= radius * radius) best = std::min(best, along);
    }
    if (std::isfinite(best)) depth.push_back(best);
  }
  ThicknessResult r;
  r.hits = static_cast<int>(depth.size());
  if (depth.empty()) return r;
  std::nth_element(depth.begin(), depth.begin() + static_cast<long>(depth.size() / 2), depth.end());
  r.thickness = depth[depth.size() / 2];
  r.status = r.thickness > 0.0 ? ThicknessResult::Status::ok : ThicknessResult::Status::no_opposite_face;
  return r;
}

}  // namespace fg

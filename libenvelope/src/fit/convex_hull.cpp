#include "envelope/convex_hull.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Extreme_points_traits_adapter_3.h>
#include <CGAL/convex_hull_3.h>

#include <algorithm>
#include <iterator>
#include <stdexcept>

namespace fg {

std::vector<int> convex_hull_vertices(const std::vector<Eigen::Vector3d>& points) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  if (points.empty()) throw std::invalid_argument("convex_hull_vertices: empty point set");
  std::vector<K::Point_3> pts;
  pts.reserve(points.size());
  for (const auto& p : points) pts.emplace_back(p.x(), p.y(), p.z());
  std::vector<int> idx(points.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<int>(i);
  std::vector<int> out;
  if (points.size() <= 4) {
    out = idx;
  } else {
    auto pmap = CGAL::make_property_map(pts);
    CGAL::extreme_points_3(idx, std::back_inserter(out),
                           CGAL::make_extreme_points_traits_adapter(pmap, K()));
  }
  std::sort(out.begin(), out.end());
  // Exact duplicates: keep one representative (the lowest index).
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace fg

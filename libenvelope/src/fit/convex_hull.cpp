#include "envelope/convex_hull.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/convex_hull_3.h>

#include <algorithm>
#include <array>
#include <iterator>
#include <map>
#include <stdexcept>

namespace fg {

std::vector<int> convex_hull_vertices(const std::vector<Eigen::Vector3d>& points) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  if (points.empty()) throw std::invalid_argument("convex_hull_vertices: empty point set");
  // Exact duplicates removed first (the lowest index represents them); CGAL's quickhull through
  // the index adapter crashed on such inputs, so it runs on plain unique points here.
  std::map<std::array<double, 3>, int> first;
  for (std::size_t i = 0; i < points.size(); ++i)
    first.emplace(std::array<double, 3>{points[i].x(), points[i].y(), points[i].z()}, static_cast<int>(i));
  std::vector<int> out;
  if (first.size() <= 4) {
    for (const auto& [p, i] : first) out.push_back(i);
  } else {
    std::vector<K::Point_3> pts;
    pts.reserve(first.size());
    for (const auto& [p, i] : first) pts.emplace_back(p[0], p[1], p[2]);
    std::vector<K::Point_3> ext;
    CGAL::extreme_points_3(pts, std::back_inserter(ext));
    for (const auto& e : ext) {
      const auto it = first.find({e.x(), e.y(), e.z()});
      if (it != first.end()) out.push_back(it->second);
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace fg

// Vertices of the convex hull of a point set (CGAL extreme_points_3, exact predicates).
// A convex body (a super-ellipsoid with n >= 1/2) contains the set iff it contains these, so the
// fits only ever test hull vertices. Coplanar and collinear sets return their 2-D / 1-D hull.
#pragma once
#include <Eigen/Core>
#include <vector>

namespace fg {

// points: M x 3 (any frame). Returns indices into points, ascending, without duplicates.
// Throws std::invalid_argument for an empty set.
std::vector<int> convex_hull_vertices(const std::vector<Eigen::Vector3d>& points);

}  // namespace fg

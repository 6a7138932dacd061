// Vertices of the convex hull of a point set (CGAL extreme_points_3, exact predicates).
// A convex body (a super-ellipsoid with n >= 1/2) contains the set iff it contains these, so the
// fits only ever test hull vertices. Coplanar and collinear sets return their 2-D / 1-D hull.
// Speed: an Akl-Toussaint prefilter first drops the points provably strictly inside the hull of
// a few extreme points (exact up to a rounding margin that only ever keeps points), so CGAL sees
// a small fraction of a blade cluster; the result is the same index set as CGAL on every point
// (convex_hull_test compares it with that path).
#pragma once
#include <Eigen/Core>
#include <vector>

namespace fg {

// points: M x 3 (any frame). Returns indices into points, ascending, without duplicates (of
// exactly equal points, the lowest index; 0.0 equals -0.0). Four or fewer distinct points: all of
// them.
// Throws std::invalid_argument for an empty set.
std::vector<int> convex_hull_vertices(const std::vector<Eigen::Vector3d>& points);

}  // namespace fg

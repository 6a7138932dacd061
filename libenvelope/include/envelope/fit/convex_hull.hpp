// Vertices of the convex hull of a point set (exact predicates: the result is CGAL
// extreme_points_3's on every input).
// A convex body (a super-ellipsoid with n >= 1/2) contains the set iff it contains these, so the
// fits only ever test hull vertices. Coplanar and collinear sets return their 2-D / 1-D hull.
// Speed: an Akl-Toussaint prefilter first drops the points provably strictly inside the hull of
// a few extreme points (exact up to a rounding margin that only ever keeps points); the rest go
// to our own quickhull with CGAL's exact orientation (behind a rounded plane test with a proven
// error bound), which hands over to CGAL extreme_points_3 the moment it meets four coplanar
// points. convex_hull_test compares the index sets with CGAL on every point.
#pragma once
#include <Eigen/Core>
#include <vector>

namespace fg {

// points: M x 3 (any frame). Returns indices into points, ascending, without duplicates (of
// exactly equal points, the lowest index; 0.0 equals -0.0). Four or fewer distinct points: all of
// them.
// Throws std::invalid_argument for an empty set or a non-finite coordinate.
std::vector<int> convex_hull_vertices(const std::vector<Eigen::Vector3d>& points);

}  // namespace fg

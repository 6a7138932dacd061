// Exact minimum distance between two solid super-ellipsoids (the clearance between envelopes of
// neighbouring blades), by GJK on the Minkowski difference A - B using the closed-form support
// function SuperEllipsoid::support_point. Both solids convex (n >= 1).
// Each iteration brackets the distance: upper bound |v| (v a point of A - B), lower bound
// v.w / |v| (w the support point of A - B towards -v); it stops when they are within
// `tolerance`. Result in metres, world frame; 0 when the solids intersect or touch.
#pragma once
#include <Eigen/Core>

#include "geometry/superellipsoid.hpp"

namespace fg {

struct ClearanceOptions {
  double tolerance = 1e-10;  // metres: stop when upper - lower bound <= tolerance
  int max_iterations = 200;  // then status max_iterations, distance = the upper bound
};

struct ClearanceResult {
  enum class Status { separated, intersecting, max_iterations };
  Status status = Status::separated;
  double distance = 0.0;     // metres (upper bound; within tolerance of the truth when separated)
  double lower_bound = 0.0;  // metres, <= true distance
  Eigen::Vector3d point_a = Eigen::Vector3d::Zero();  // closest point on A (world, metres)
  Eigen::Vector3d point_b = Eigen::Vector3d::Zero();  // closest point on B
  int iterations = 0;
};

ClearanceResult superellipsoid_clearance(const SuperEllipsoid& a, const SuperEllipsoid& b,
                                         const ClearanceOptions& opt = {});

// The same between the segment [p0, p1] (A; p0 == p1 allowed) and a solid super-ellipsoid (B):
// a capsule axis's distance to an envelope (the capsule's surface clearance is it less the
// radius). lower_bound is certified (the support function's bound); `distance` the upper bound.
ClearanceResult segment_superellipsoid_clearance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                                 const SuperEllipsoid& b, const ClearanceOptions& opt = {});

}  // namespace fg

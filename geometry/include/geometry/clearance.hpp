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

}  // namespace fg

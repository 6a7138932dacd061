// Closest points between a point, segments and triangles (world frame, metres; Ericson,
// Real-Time Collision Detection, 5.1.5 and 5.1.9).
#pragma once
#include <Eigen/Core>

namespace fg {

// Closest point of the triangle (a, b, c) to p.
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c);

// Closest points of the segments [p0, p1] and [q0, q1] (either may be a point): on_p, on_q.
// Returns their distance.
double closest_segment_segment(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                               const Eigen::Vector3d& q0, const Eigen::Vector3d& q1, Eigen::Vector3d& on_p,
                               Eigen::Vector3d& on_q);

}  // namespace fg

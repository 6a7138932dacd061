// The point of a segment where a super-ellipsoid's sigma (eq. 15) is smallest: the "closest
// point" of a capsule's axis, through which a body gets its barrier row (whole_body_rows.hpp).
// sigma is convex along any line for n >= 1 (a sum of |affine|^(2n)), so d sigma / ds is
// nondecreasing in s and the minimiser is found by bisection on its sign, safeguarded Newton
// steps, to |ds| <= s_tol. Ties (a flat minimum) resolve to the smallest s.
#pragma once
#include <Eigen/Core>

#include "geometry/superellipsoid.hpp"

namespace fg {

struct SegmentSigma {
  double s = 0.0;                                 // in [0, 1]: p = a + s (b - a)
  Eigen::Vector3d p = Eigen::Vector3d::Zero();    // m, base frame
  double sigma = 0.0;                             // sigma(p), the minimum over the segment
};

// a, b: segment ends (m, base frame; a == b allowed). s_tol: tolerance on s (default 1e-10).
SegmentSigma segment_min_sigma(const SuperEllipsoid& se, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               double s_tol = 1e-10);

// A lower bound on sigma over the segment, from its distance D to the centre: every point has
// |q|_2 >= D, so some |q_i| >= D / sqrt(3) and sigma >= (D / (sqrt(3) s_max))^(2n) - 1.
// Cheap (no power per point): for skipping pairs that cannot hold the minimum.
double segment_sigma_lower_bound(const SuperEllipsoid& se, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

// Distance (m) from point c to the segment [a, b].
double point_segment_distance(const Eigen::Vector3d& c, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace fg

// The point of a segment where a super-ellipsoid's sigma (eq. 15) is smallest: the "closest
// point" of a capsule's axis, through which a body gets its barrier row (whole_body_rows.hpp).
// sigma is convex along any line for n >= 1 (a sum of |affine|^(2n)), so d sigma / ds is
// nondecreasing in s and the minimiser is found by bisection on its sign, safeguarded Newton
// steps, to |ds| <= s_tol. Ties (a flat minimum) resolve to the smallest s. The derivatives are
// taken in the scaled local frame (one power per axis per step); sigma at the result is
// SuperEllipsoid::sigma's.
#pragma once
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "geometry/superellipsoid.hpp"

namespace fg {

struct SegmentSigma {
  double s = 0.0;                                 // in [0, 1]: p = a + s (b - a)
  Eigen::Vector3d p = Eigen::Vector3d::Zero();    // m, base frame
  double sigma = 0.0;                             // sigma(p), the minimum over the segment
};

// a, b: segment ends (m, base frame; a == b allowed). s_tol: tolerance on s (default 1e-10).
// s_hint (optional, in [0, 1]; outside: none): where the minimum is expected, e.g. the last
// control step's minimiser of the same pair. An end hint tries that end first; an inside hint
// starts the search there, so a good hint takes one or two derivative evaluations instead of
// four to six. The result is the same minimiser to s_tol with or without it (tested).
SegmentSigma segment_min_sigma(const SuperEllipsoid& se, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               double s_tol = 1e-10, double s_hint = -1.0);

// Whether the segment reaches into the set: min over it of sigma <= 0, decided without the
// minimiser itself - a point with sigma <= 0 proves it, and convexity (sigma above each end's
// tangent) proves the contrary as soon as the tangents cross above 0 (a relative 1e-12 kept for
// rounding). One power per axis per evaluation. For the guidance plan's conflict test.
bool segment_enters(const SuperEllipsoid& se, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

// A lower bound on sigma over the segment: in the scaled local frame u = R^T (p - c) / s_axes
// (sigma = sum_i |u_i|^(2n) - 1) the segment keeps |u|_2 >= D_u, its distance to the origin there,
// and the power-mean inequality gives sum_i |u_i|^(2n) >= 3 (|u|_2^2 / 3)^n, so
// sigma >= 3^(1-n) D_u^(2n) - 1 (less a relative 1e-12 for rounding). Cheap (one power): for
// skipping pairs that cannot hold the minimum or cannot be inside. Tight for thin sets (a plate's
// short axis scales its distance), unlike a bound from the centre distance / largest semi-axis.
double segment_sigma_lower_bound(const SuperEllipsoid& se, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

// D_u^2 of the bound above: the squared distance from the origin to the segment in the scaled
// local frame. The segment is outside the set wherever D_u^2 > 3^(1 - 1/n) (no power per call
// when the threshold is kept per set).
double scaled_segment_distance2(const SuperEllipsoid& se, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

// The threshold on scaled_segment_distance2 above which the segment is outside the set:
// 3^(1 - 1/n), raised by a relative 1e-12 so that rounding in D_u^2 never calls a touching
// segment outside. Keep it per set (one power).
double scaled_segment_outside_threshold(double exponent);

// The pieces of the bounds above, for a caller that keeps D_u per pair and step (the whole-body
// check and rows share it): D_u itself, and each bound from it (the same bits as the calls above).
double scaled_segment_distance(const SuperEllipsoid& se, const Eigen::Vector3d& a, const Eigen::Vector3d& b);
double sigma_lower_bound_at_scaled_distance(double du, double exponent);
double distance_lower_bound_at_scaled_distance(const SuperEllipsoid& se, const Eigen::Vector3d& a,
                                               const Eigen::Vector3d& b, double du, double gauge_factor);

// A lower bound (m) on the Euclidean distance from the segment to the super-ellipsoid's solid
// (negative: no bound, the segment may touch it): the larger of the centre distance less |s|_2
// and (g - 1) s_min, g a lower bound of the gauge |u|_(2n) on the segment (proof in the source).
// For culling pairs that cannot come close (whole_body_rows.hpp).
double segment_distance_lower_bound(const SuperEllipsoid& se, const Eigen::Vector3d& a, const Eigen::Vector3d& b);
// Its constant 3^(1/(2n) - 1/2), for a caller that keeps it per set.
double segment_gauge_factor(double exponent);
// Its gauge bound alone, (g - 1) s_min (s_min = the smallest semi-axis), shaved alike: never above
// distance_lower_bound_at_scaled_distance, so a pair it puts beyond a distance is beyond it by
// both (the centre bound need not be computed).
double gauge_distance_lower_bound(double du, double gauge_factor, double s_min);
// The same bound at a known sigma (a point's, or an axis's smallest): (g - 1) s_min with
// g = (sigma + 1)^(1/2n) the gauge there (0 for sigma <= -1), less a relative 1e-12 for rounding.
// The tip's clearance (sample_verifier.hpp TipCheck) and the bodies' (WholeBodyRows::check).
inline double sigma_distance_lower_bound(double sigma, double exponent, double s_min) {
  const double d = (std::pow(std::max(sigma + 1.0, 0.0), 1.0 / (2.0 * exponent)) - 1.0) * s_min;
  return d - 1e-12 * std::abs(d);
}

// Distance (m) from point c to the segment [a, b].
double point_segment_distance(const Eigen::Vector3d& c, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace fg

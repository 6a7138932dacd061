// Exact intersection of a line with a solid super-ellipsoid (paper eq. 8, CONTRACT sigma).
//   p(t) = origin + t * direction   (world frame, metres; direction need not be unit length,
//                                    t is then in units of |direction|)
// Along the line, f(t) = sum_i |q_i(t)/s_i|^(2n) is convex for n >= 1/2, so the solid meets the
// line in one closed interval [t_enter, t_exit] (possibly empty). Method: clip t to the line's
// intersection with the local box |q_i| <= s_i; Newton on f = 1 from each end of the clipped
// segment (monotone by convexity: a sign change of f' first proves a miss); if that does not
// converge (near-tangent line), find the minimum of f (safeguarded Newton on f'), report no hit
// when f_min > 1, else each root in its monotone bracket by safeguarded Newton-bisection.
// n = 1 (ellipsoid) is solved in closed form (stable quadratic).
// Guarantees: t_enter <= t_exit; each root is accurate to a few ulps of the bracket, i.e. far
// below 1e-9 m for bodies of metre size; f(t) <= 1 (to rounding) on the whole interval.
#pragma once
#include <Eigen/Core>

#include "geometry/superellipsoid.hpp"

namespace fg {

struct RayInterval {
  bool hit = false;      // false: the line misses the solid (t_enter/t_exit undefined)
  double t_enter = 0.0;  // smallest t with f(t) <= 1
  double t_exit = 0.0;   // largest t with f(t) <= 1
};

// The interval of the whole line (t unbounded) inside the solid s. direction must be non-zero.
RayInterval intersect_ray_superellipsoid(const SuperEllipsoid& s, const Eigen::Vector3d& origin,
                                         const Eigen::Vector3d& direction);

// Same in the body's scaled local frame: u(t) = u0 + t du with u = q / s (so the solid is
// sum |u_i|^(2n) <= 1). The hot path of the Embree callbacks; exponent n >= 1.
// need_exit = false: only t_enter is computed (t_exit = t_enter), for closest-hit queries.
RayInterval intersect_ray_unit_superellipsoid(const Eigen::Vector3d& u0, const Eigen::Vector3d& du,
                                              double exponent, bool need_exit = true);

}  // namespace fg

// One super-ellipsoid around one cluster (paper section III.B-C, and the baselines).
//   paper:   centre p0 = c0 - (t/2) n0 (eq. 9; c0 the cluster point nearest the cluster mean, n0
//            the cluster normal of eq. 6); Z~ = n0, X~ = world X (or Y, whichever the cluster
//            extends along more) projected onto the plane orthogonal to n0 (eqs. 10-12);
//            initial semi-axes by the "Pythagorean theorem": with h = half the world-axis extents
//            of the enclosure set, a0 = ||diag(h) X~||, b0 = ||diag(h) Y~|| (the half-extent box
//            measured along each local axis); c = t * c_scale, raised to 2^(1/2n) max|q_z| when
//            that is larger (eqs. 13-14 only grow a and b, so a point beyond the z-slab could never
//            be enclosed); then while a point is outside, p_out = the point of largest level,
//            sigma_x += rho if |(p_out - p0).X~| / a >= |(p_out - p0).Y~| / b else sigma_y += rho,
//            and a = sigma_x a0, b = sigma_y b0 (eqs. 13-14; absolute values: the literal signed
//            test grows the wrong axis for points on the negative side; divided by a, b: with raw
//            projections and a0 >> b0 the loop can grow a forever). Exponent paper_exponent.
//   optimal: (ours) exact minimum-volume semi-axes for a pose (min_volume_axes.hpp) over the
//            hull vertices, then searches that each keep every point enclosed: the rotation about
//            the normal (grid + golden section), the full rotation (from those axes and from
//            PCA axes, NLopt BOBYQA, best kept), the centre, and the exponent n in [1, max_exponent]
//            with a final joint polish. `stages` holds the volume after each step. The same
//            search (rotation, centre, n, joint) is also run from the best of the three
//            baselines below, and the smallest of all results (both searches and the baselines
//            themselves) is returned: optimal's volume is <= paper's, mvse's and sphere's on the
//            same cluster by construction, and its cost is theirs plus the two searches.
//   sphere:  minimum enclosing sphere (CGAL Min_sphere_of_spheres_d), n = 1, identity rotation.
//   mvse:    the paper's MVSE baseline: minimum-volume enclosing super-ellipsoid over centre,
//            rotation and semi-axes at the fixed shape parameter n = paper_exponent (the paper's
//            n of eq. 7; the exponent is not one of its variables), started from CGAL
//            Approximate_min_ellipsoid_d (same exact inner axes, NLopt outer).
//   mvee:    the outside anchor: a plain minimum-volume enclosing ellipsoid (n = 1) per cluster,
//            our Khachiyan iteration (step below 1e-7) over the hull vertices, scaled up only as
//            far as needed to hold every point with the margin (a flat set: exact axes at the
//            PCA pose). Not one of optimal's seeds (slow on thin clusters); measured instead.
// All points are metres in the world frame. Every method returns a super-ellipsoid with
// level <= 1 - level_margin at every point of `enclose`, or status cannot_enclose.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "geometry/superellipsoid.hpp"

namespace fg {

enum class FitMethod { paper, optimal, sphere, mvse, mvee };

struct FitOptions {
  FitMethod method = FitMethod::optimal;
  double thickness = 0.0;       // t (m), > 0 for paper and optimal (eq. 9)
  double c_scale = 1.0;         // paper: c = t * c_scale
  double rho = 0.02;            // paper: growth gain of eq. 14
  double paper_exponent = 2.0;  // paper and mvse: n (the paper writes n >= 2); optimal: starting n
  // Optimal: n searched in [1, max_exponent]. Every cluster of the bundled blades presses
  // against 4; 16 gives near-box shapes, 4-16% smaller chains on every bundled mesh at the same
  // time, but fg-filter's paper guidance and sigma barrier fail on them, and one of the four
  // inspection study cases then fails its dwell check (docs/envelope.md "The exponent's upper
  // bound"). Above 29, sigma = sum |q_i / s_i|^(2n) - 1 would overflow within 2e5 semi-axes.
  double max_exponent = 4.0;
  double min_semi_axis = 1e-5;  // m, lower bound on any semi-axis
  int evaluations = 60;         // optimal/mvse: NLopt evaluations per search step
  // Optimal: a search step (one NLopt run) stops when its last move gains less than this in
  // log-volume (1e-3: a 0.1% smaller volume); 1e-9 runs every step to convergence. The mvse
  // baseline always runs to convergence, so optimal's mvse candidate is `--method mvse` itself.
  // In (0, 1), else std::invalid_argument.
  double step_tolerance = 1e-3;
  double level_margin = 1e-9;   // final level <= 1 - level_margin at every point
  // Optimal and mvse: the inner semi-axis solves end with the exact active-set optimum
  // (MinAxesOptions::exact: fewer Newton steps, the optimum to rounding instead of to the
  // barrier's 1e-10 gap). The searches then take other paths, so the envelope differs in its
  // last digits or, through them, by a search's local optimum; off by default.
  bool exact_axes = false;
  // Optimal only: a shape to start from (not owned; e.g. the previous fit of a cluster that lost
  // points). With warm_start_only the search runs from it alone (rotation, centre, n, joint;
  // `evaluations` each): a cheap refit whose volume is <= the warm start's when the warm start
  // encloses `enclose` (it is one of the candidates). Otherwise it is one more seed.
  const SuperEllipsoid* warm_start = nullptr;
  bool warm_start_only = false;
  // With warm_start: max_level(*warm_start, enclose) when the caller has computed it (it is
  // then not computed again; the same value), < 0 = not known.
  double warm_start_level = -1.0;
};

struct FitStages {  // volumes (m^3) after each optimal-mode step (search from the paper pose)
  double paper_pose = 0, about_normal = 0, full_rotation = 0, centre = 0, exponent = 0;
  double best_baseline = 0;  // optimal: the smallest of paper, mvse, sphere (the second seed)
  double kept = 0;           // the volume returned (<= exponent and <= best_baseline)
};

struct FitResult {
  enum class Status { ok, cannot_enclose };
  Status status = Status::cannot_enclose;
  SuperEllipsoid shape;
  double max_level = 0.0;  // largest level over `enclose`
  FitStages stages;
  int evaluations = 0;     // inner exact solves (optimal/mvse)
};

// samples: the cluster's cloud points (M >= 1); normal: the cluster normal (unit, eq. 6);
// enclose: the set to enclose (the samples, or their cover hexagons), non-empty.
// Throws std::invalid_argument for empty sets, thickness <= 0 where needed, bad options.
FitResult fit_superellipsoid(const std::vector<Eigen::Vector3d>& samples, const Eigen::Vector3d& normal,
                             const std::vector<Eigen::Vector3d>& enclose, const FitOptions& opt = {});

// Largest level sum_j |q_j/s_j|^(2n) over the points (the guarantee check).
double max_level(const SuperEllipsoid& se, const std::vector<Eigen::Vector3d>& points);

}  // namespace fg

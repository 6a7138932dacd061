// The smallest semi-axes that enclose a point set for a FIXED centre, rotation and exponent.
// With q_i = R^T (p_i - center) and u_j = s_j^(-2n), enclosure of p_i is the LINEAR constraint
//   sum_j |q_ij|^(2n) u_j <= 1,
// and the volume 8 abc Gamma(1+1/2n)^3/Gamma(1+3/2n) is proportional to prod_j u_j^(-1/2n), so the
// minimum-volume semi-axes maximise sum_j log u_j over that polyhedron: a convex problem in three
// unknowns, solved here to optimality (log-barrier Newton, with constraint generation so that
// only the few nearly active points enter the Newton systems). Coordinates are scaled by the
// largest |q_ij| first, so the powers stay in [0, 1].
// Guarantee: every point has level sum_j |q_ij / s_j|^(2n) <= 1 - level_margin in the returned
// semi-axes (checked over all points, not only the active ones).
#pragma once
#include <Eigen/Core>
#include <vector>

namespace fg {

struct MinAxesOptions {
  double min_semi_axis = 1e-5;  // metres: lower bound on each s_j (flat or collinear clusters)
  double gap = 1e-10;           // barrier duality gap in log-volume units (relative volume error)
  double level_margin = 1e-9;   // every point ends with level <= 1 - level_margin
  // Indices into `points` that join the first constraint set (not owned; nullptr = none), e.g.
  // the active set of the previous solve at a nearby pose: fewer constraint-generation rounds.
  // The result is the same optimum either way (to the gap); only the work depends on it.
  const std::vector<int>* start = nullptr;
  // true: each barrier centring is followed by a KKT test of the rows of largest multiplier as
  // the active set, and the first that passes ends the solve with the exact optimum (few Newton
  // steps); false: the barrier alone, to `gap` (the independent reference in the tests).
  bool exact = false;
};

struct MinAxesResult {
  enum class Status { optimal, failed };
  Status status = Status::failed;
  Eigen::Vector3d semi_axes = Eigen::Vector3d::Zero();  // a, b, c (m)
  Eigen::Vector3d u = Eigen::Vector3d::Zero();          // s_j^(-2n) in scaled units (for tests)
  double scale = 1.0;                                   // L: coordinates were divided by it
  double log_volume = 0.0;                              // log of the closed-form volume (m^3)
  std::vector<int> active;                              // indices of the constraints in the final solve
  std::vector<double> multipliers;                      // barrier dual estimates for `active`
  int newton_steps = 0;
};

// points: M x 3 world coordinates (metres); rotation columns = local axes; exponent n >= 1.
// Throws std::invalid_argument for an empty set or n < 1.
MinAxesResult min_volume_axes(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& center,
                              const Eigen::Matrix3d& rotation, double exponent, const MinAxesOptions& opt = {});

namespace detail {
// The barrier's Newton direction -H^-1 g, H symmetric positive definite given by its lower
// triangle (the upper one is not read), by its Cholesky factor in the operations and order of
// Eigen::LLT<Matrix3d> (the unblocked factorisation; the solve unrolled for a fixed-size vector:
// forward then back substitution, each row a dot product): the same bits without LLT's
// bookkeeping (its L1 norm, copies and flags). Like LLT, a factorisation that meets a pivot <= 0
// stops there and the solve uses the factor as it stands.
Eigen::Vector3d newton_direction(Eigen::Matrix3d H, const Eigen::Vector3d& g);
}  // namespace detail

}  // namespace fg

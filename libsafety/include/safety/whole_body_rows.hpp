// Whole-body barriers for the Franka: one relative-degree-2 barrier row (eqs. 2-4, 21) per
// (body capsule, super-ellipsoid) pair, on the same decision u (the joint torque) as the tip's
// rows, through the Jacobian of the capsule axis point where the pair's barrier is smallest.
//
// Pair (c, i): barrier set = offset_superellipsoid(envelope[i], radius_c + clearance) (barrier.hpp:
// holds every point within radius_c + clearance of the super-ellipsoid, so an axis kept outside it
// keeps the capsule's surface more than `clearance` from the envelope), h = its sigma at the capsule axis point
// p* = argmin over the axis segment (segment_sigma.hpp). The row treats p* as a point fixed to
// its link, with J* = point_jacobian, and the affine joint model ddq = ddq0 + Bq u:
// p*dd = J* ddq0 + dJ* dq + J* Bq u; barrier_row (barrier.hpp) in acceleration form, mapped
// through J* Bq (accel_row_to_decision). For an interior p* the minimum slides along the
// axis; d^2/dt^2 of min_s h = h_tt - h_st^2 / h_ss (h_ss = d^T Hess d > 0, d = axis vector), so
// the row subtracts the sliding term from psi2 (sliding_term below; WholeBodyOptions::
// sliding_correction; h = sigma or the radial form, whose Hessian is phi' Hess sigma +
// phi'' grad grad^T for phi(sigma) = (sigma + 1)^(1/2n) - 1; both convex along the axis, with
// the same minimiser).
// Sampled-data margin: as the tip's, per pair, from the QP's one BarrierRowBuilder (row id
// id_offset + pair).
// Culling: a pair gets no row while the axis segment is provably farther than cull_distance from
// the barrier set (segment_distance_lower_bound: the larger of a bounding-sphere and a gauge
// bound, segment_sigma.hpp). A pair
// coming into range must already satisfy psi1 = hd + a1 h >= 0 (the state is inside the
// HOCBF's safe set C1 ^ C2 when its row starts, so Definition 2 applies from then on); a pair
// that does not is counted in late_rows() (a failed assumption, reported by the filter).
// The tool capsule's tip end is the tip's own row when tip_clearance >= tool radius: no
// duplicate row there.
#pragma once
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "geometry/superellipsoid.hpp"
#include "safety/barrier.hpp"
#include "safety/barrier_row_builder.hpp"
#include "safety/constraint_rows.hpp"
#include "safety/franka_bodies.hpp"
#include "safety/segment_sigma.hpp"

namespace fg {

struct WholeBodyOptions {
  bool enabled = true;
  double tool_length = 0.10;   // m, flange to tip along flange z
  double tool_radius = 0.004;  // m, endoscope shaft radius
  double cull_distance = 0.05; // m, see above
  double clearance = 0.001;    // m, kept between every body's surface and the envelope (>= 0)
  // Barrier form of the body rows (alpha1, alpha2 from the filter's BarrierOptions). Radial by
  // default: homogeneous of degree 1 (a gauge distance), better conditioned than sigma for thin
  // plates (n = 4: sigma ~ distance^8); both gave 0 infeasible steps on the paper scene
  // (docs/filter.md).
  BarrierForm form = BarrierForm::radial;
  // Subtract the sliding term (sliding_term): the row then holds the minimum over the axis as
  // its closest point slides, not only the link-fixed point, so a closest point sliding along the
  // shaft cannot sink into its set (docs/filter.md, "Whole body"). Off (--body-sliding off): the
  // row is exact for a minimum at an axis end and an estimate inside.
  bool sliding_correction = true;
};

// The smallest barrier value over all pairs at one state, and who holds it.
struct BodyCheck {
  double h_min = std::numeric_limits<double>::infinity();  // min sigma of the offset sets on the axes
  int capsule = -1, superellipsoid = -1;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  bool inside = false;  // some pair's sigma < -sigma_tolerance (a body part inside its offset set)
  int inside_capsule = -1, inside_superellipsoid = -1;
  double inside_sigma = 0.0;
  static constexpr int kMaxCapsules = 24;
  double capsule_min[kMaxCapsules];  // per capsule: its smallest sigma over the pairs evaluated (+inf
                                     // when all were pruned: then > 0 by segment_sigma_lower_bound);
                                     // with floors (check()), only its minimum with the floor is exact
  bool capsule_inside[kMaxCapsules];
  int capsule_inside_superellipsoid[kMaxCapsules];  // per capsule: an inside pair's, the deepest by sigma (-1: none)
  // per capsule: a certified lower bound (m) on its axis's distance to the barrier sets, hence on
  // its surface's distance to the envelope less the clearance (negative: may be inside): per pair
  // (g - 1) s_min of the set, g the gauge at the axis's smallest sigma where the pair was
  // evaluated, else the gauge bound of segment_sigma.hpp
  double capsule_clearance[kMaxCapsules];
  BodyCheck() {
    for (int c = 0; c < kMaxCapsules; ++c) {
      capsule_min[c] = std::numeric_limits<double>::infinity();
      capsule_inside[c] = false;
      capsule_inside_superellipsoid[c] = -1;
      capsule_clearance[c] = std::numeric_limits<double>::infinity();
    }
  }
};

// The sliding term subtracted from a body row's psi2 (sliding_correction): hss = d^T Hess d,
// hst = d^T Hess v* + grad . (w x d) at the axis minimiser s in (0, 1). On the quadratic model
// h(s + x, t + r) - h(s, t + r) = hst r x + hss x^2 / 2, the minimum over the axis
// (x in [-s, 1 - s]) at r = tau lies `drop` below the link-fixed point's value; the term is
// 2 drop / tau^2. While the minimiser stays on the axis over tau it is hst^2 / hss exactly
// (d^2/dt^2 of min_s h less that of the fixed point); where it would leave the axis (an axis nearly
// parallel to a flat face: hss -> 0, the closest point jumps to an end) the axis's end bounds
// it by 2 |hst| (1 - s or s) / tau. tau = 1 / (alpha1 + alpha2), the barrier's response time.
double sliding_term(double hss, double hst, double s, double tau);

// A barrier row in acceleration form (barrier_row with drift 0, B = I: grad . pdd >= rhs)
// mapped to the decision: pdd = drift + B u  ->  (B^T grad) . u >= rhs - grad . drift; psi2_free
// becomes psi2 at u = 0.
void accel_row_to_decision(BarrierRow& row, const Eigen::Vector3d& drift, const Eigen::Matrix<double, 3, 7>& B,
                           ConstraintRows::Row& a);

class WholeBodyRows {
 public:
  // envelope: validated super-ellipsoids; tip_clearance: the tip row's clearance (m).
  // Throws std::invalid_argument for a tool length or radius <= 0 or a negative cull distance or
  // clearance.
  WholeBodyRows(const std::vector<SuperEllipsoid>& envelope, const WholeBodyOptions& opt, double tip_clearance);

  const std::vector<BodyCapsule>& capsules() const { return caps_; }
  int superellipsoids() const { return nse_; }
  int pairs() const { return static_cast<int>(grown_.size()); }  // capsule c, se i: c * nse + i
  const SuperEllipsoid& barrier_set(int pair) const { return grown_[pair]; }
  double clearance() const { return clearance_; }

  // Appends the rows of the pairs in range at the state (frames fr at q, joint velocity dq),
  // with the affine model (ddq0, Bq); their right-hand sides (and the sampled-data margin) from
  // `builder`, row id id_offset + pair, for a step begun there (BarrierRowBuilder::begin_step).
  void append_rows(const FrankaFrames& fr, const Vector7d& dq, const Vector7d& ddq0, const Matrix7d& Bq,
                   const BarrierOptions& bo, BarrierRowBuilder<7>& builder, int id_offset, ConstraintRows& rows);

  // The whole-body figures of one sample, exact: h_min, its holder, and the inside flags (no
  // culling; a pair is skipped only when segment_sigma_lower_bound proves it outside and unable to
  // hold the sample's minimum or its capsule's). floors (one per capsule, optional): the run's
  // smallest sigma per capsule so far; a pair that cannot go below it is skipped too, so
  // capsule_min[c] is exact only as min(capsule_min[c], floors[c]), which is all a run-wise
  // minimum needs.
  BodyCheck check(const FrankaFrames& fr, const std::vector<double>* floors = nullptr) const;
  // The last check()'s per-pair certified lower bounds (m) on the axis's distance to the pair's
  // barrier set (their minimum per capsule is BodyCheck::capsule_clearance), and each set's
  // smallest semi-axis (m).
  const std::vector<double>& pair_distance_lower_bounds() const { return lb_; }
  double pair_s_min(int pair) const { return s_min_[pair]; }

  long late_rows() const { return late_rows_; }
  const std::string& first_late() const { return first_late_; }

 private:
  std::vector<BodyCapsule> caps_;
  std::vector<SuperEllipsoid> grown_;
  std::vector<double> gauge_factor_;  // segment_gauge_factor per pair
  std::vector<double> s_min_;         // and the grown set's smallest semi-axis
  int nse_ = 0;
  double cull_ = 0.0, clearance_ = 0.0;
  BarrierForm form_ = BarrierForm::radial;
  bool sliding_ = false;
  bool tip_covers_tool_end_ = false;
  mutable std::vector<double> lb_;  // check()'s scratch: per pair, its distance lower bound (m)
  mutable std::vector<double> du_;  // check()'s scratch: per pair, D_u (segment_sigma.hpp), for append_rows at the same state
  mutable bool du_valid_ = false;
  mutable Eigen::Vector3d ends_[2 * BodyCheck::kMaxCapsules];
  // The last check()'s minimisers per pair, with the segment they were found on: append_rows at
  // the same state reuses them.
  mutable std::vector<char> checked_;
  mutable std::vector<SegmentSigma> check_ss_;
  mutable std::vector<Eigen::Vector3d> check_a_, check_b_;
  // Per pair, the minimiser's s where it was last found (a step earlier, usually): the next
  // search's hint (segment_min_sigma). -1: none yet.
  mutable std::vector<double> hint_;
  bool have_prev_ = false;
  long late_rows_ = 0;
  std::string first_late_;
};

}  // namespace fg

// Force guidance of FG-HOCBF (section IV.A-B, eqs. 15-19, Remarks 2 and 3), one tracker for
// all super-ellipsoids of an envelope. Call update() once per control step, in time order.
//
// Per super-ellipsoid i, with the judgment set J_i = se_i.enlarged(0.5, 0.2) (eqs. 15, 16):
// - p1: the first reference sample with sigma_Ji(p_ref) <= 0 after one with sigma_Ji > 0
//   (the reference meets J_i). A reference that starts inside J_i never triggers it.
// - theta (eq. 17) = angle between the reference velocity v1 at p1 and S~, the column of R of
//   the shortest semi-axis. Guidance only when theta is not in (70, 110) degrees (Remark 2).
// - Desired direction (eq. 18), our reading: eta_i are the semi-axis lengths of J_i; i ranges
//   over the two axes other than S~ (moving along the normal is moving into the surface);
//   L_i = beta |(p1 - p0).R_i| / eta_i + (1 - beta) |v1_i| / sum_j |v1_j| (sum over those two
//   axes, v1 in local coordinates); the axis with the largest L_i is chosen; its sign: see
//   GuidanceSign below (default: the signed eq. 18 score).
// - F_a = eta_a (2 / (1 + exp(-tau t)) - 1) along that direction (eq. 19), t = time since p1;
//   active from p1 until p2 (see GuidanceEnd below) or after max_a_duration. Generated once per
//   super-ellipsoid (Remark 3).
// - F_b = eta_b (2 / (1 + exp(-tau t)) - 1) along the unit reference velocity at p2, t = time
//   since p2, for exactly b_duration (1 s, Remark 3).
// The returned force (N, base frame) is the sum over super-ellipsoids; the filter adds it to F_no.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "geometry/superellipsoid.hpp"

namespace fg {

// Sign of the chosen eq. 18 axis (the paper does not give it):
// - surface_rim: towards the nearer rim of the SURFACE: from p1 projected onto J's
//   mid-plane, march (rim_step) both ways along R_axis until outside every judgment set of the
//   envelope; the shorter way wins (ties: as element). A surface enveloped by several
//   super-ellipsoids has overlapping judgment sets, and the nearer rim of one of them may be the
//   seam to the next one ("the shortest detour path" of Remark 2).
// - element: the sign of (p1 - p0).R_axis, the nearer rim of this super-ellipsoid alone
//   (identical for a surface enveloped by one super-ellipsoid: its chord is symmetric).
// - velocity: the sign of v1.R_axis, where the reference is heading (element if 0).
// - score (default): the sign of eq. 18's own score without the absolute values,
//   beta (p1 - p0).R_axis / eta_axis + (1 - beta) v1_axis / sum_j |v1_j|: the position and the
//   velocity vote with the same weights that chose the axis (element if 0).
// The rules measured against each other: docs/guidance.md "Sign and end rules".
enum class GuidanceSign { surface_rim, element, velocity, score };
// End of F_a (p2 of Remark 3, "from sigma(p1) = 0 to sigma(p2) > 0"). The robot is held off the
// surface by the barrier and may never enter the thin judgment set, so "sigma_J(p_robot) > 0"
// taken literally holds from the start; the readings:
// - passed: the robot is on the far side of J's mid-plane from p1 (it has bypassed the
//   surface: p2 is "a certain distance along the desired direction" and past it) and beside it
//   (its projection onto the mid-plane outside every judgment set).
// - beside_rim (the closest literal reading: sigma_J > 0 of the point the robot bypasses): the
//   robot's projection onto J's mid-plane is outside every judgment set.
// - entered_left: the robot, having been inside J, is outside again, or is beyond J's rim
//   along the chosen axis within J's normal slab.
// - cleared (default; Remark 3's sigma(p2) > 0 for the slab the robot bypasses): as passed,
//   but the robot must be beyond J's whole normal half-thickness on the far side, not only past
//   its mid-plane (a tilted judgment set's mid-plane is off the surface beside the rim).
// All end after max_a_duration at the latest. How the rules compare: docs/guidance.md.
enum class GuidanceEnd { beside_rim, entered_left, passed, cleared };

struct GuidanceOptions {
  double shortest_gain = 0.5;  // judgment set: shortest semi-axis x (1 + 0.5)   (section IV.A)
  double other_gain = 0.2;     // the others x (1 + 0.2)
  double theta_low = 70.0;     // degrees: no guidance for theta in (theta_low, theta_high)
  double theta_high = 110.0;
  double beta = 0.5;            // eq. 18 weighting, in [0, 1]
  double eta_a = 40.0;          // N, bound of F_a (eq. 19)
  double eta_b = 10.0;          // N, bound of F_b (docs/guidance.md "Sign and end rules")
  double tau = 20.0;            // 1/s, growth rate (eq. 19)
  double b_duration = 1.0;      // s (Remark 3)
  double max_a_duration = 2.0;  // s, safety stop for F_a
  GuidanceSign sign = GuidanceSign::score;
  GuidanceEnd end = GuidanceEnd::cleared;
  double rim_step = 5e-4;  // m, march step of surface_rim
  double rim_max = 2.0;    // m, march limit
  // Beyond the paper (off = paper): while F_a is active, the filter drops the
  // stiffness part of F_no that opposes F_a's direction d (K e -> K e - min(0, K e.d) d), so
  // the reference pulling through the surface cannot cancel F_a and deadlock the tip at a rim.
  bool hold_pd = false;
  // Beyond the paper (0 = off = paper, F_a's bound is eta_a): eq. 19's bound for this event
  // eta_a' = min(eta_a, rim_stiffness (rim distance + rim_margin)), rim distance = from p1's
  // in-plane projection to the rim along the chosen direction. Against a PD of stiffness K the
  // tip settles eta_a / K to the side of the reference, whatever the surface's size; with
  // rim_stiffness = K the tip is guided just past the rim.
  double rim_stiffness = 0.0;  // N/m (the filter's K for "just past the rim")
  double rim_margin = 0.01;    // m
};

// One guidance decision (a record per super-ellipsoid whose judgment set the reference met).
struct GuidanceEvent {
  int superellipsoid = -1;
  double theta_deg = 0.0;                                 // eq. 17
  bool guided = false;                                    // theta outside (70, 110)
  int axis = -1;                                          // chosen local axis (0, 1, 2) of eq. 18
  double sign = 0.0;                                      // +1 / -1 along R_axis
  Eigen::Vector3d direction_a = Eigen::Vector3d::Zero();  // unit F_a direction (base frame)
  Eigen::Vector3d direction_b = Eigen::Vector3d::Zero();  // unit F_b direction
  Eigen::Vector3d p1 = Eigen::Vector3d::Zero(), p2 = Eigen::Vector3d::Zero();
  double L[3] = {0.0, 0.0, 0.0};             // eq. 18 scores (0 for the normal axis)
  double rim_plus = -1.0, rim_minus = -1.0;  // guided: distances to the rim along +-R_axis (m)
  double eta_a = 0.0;                        // eq. 19 bound of F_a used for this event (N)
  double t1 = 0.0;                           // start of F_a (s)
  double t2 = -1.0;                          // end of F_a = start of F_b (-1: not reached)
  double tb_end = -1.0;                      // end of F_b (-1: not reached)
};

class ForceGuidance {
 public:
  // Throws std::invalid_argument for options out of range.
  ForceGuidance(const std::vector<SuperEllipsoid>& envelope, const GuidanceOptions& opt = {});
  // t in s; p_ref, v_ref: reference position (m) and velocity (m/s); p: the robot's tip (m).
  // Returns the guiding force F_a + F_b (N) to hold over the next period.
  Eigen::Vector3d update(double t, const Eigen::Vector3d& p_ref, const Eigen::Vector3d& v_ref,
                         const Eigen::Vector3d& p);
  const std::vector<GuidanceEvent>& events() const { return events_; }
  const std::vector<SuperEllipsoid>& judgment() const { return judge_; }
  // Sum of the unit directions of the F_a forces active after the last update() (0: none).
  const Eigen::Vector3d& active_a() const { return active_a_; }

 private:
  enum class Phase { waiting, a, b, done };
  struct Track {
    Phase phase = Phase::waiting;
    bool prev_outside = false;
    bool seen_prev = false;
    bool robot_inside = false;
    int event = -1;
  };
  // update()'s steps: an event when the reference enters judgment set i (eqs. 17-18), and the
  // end of its F_a (GuidanceOptions::end).
  GuidanceEvent start_event(std::size_t i, double t, const Eigen::Vector3d& p_ref, const Eigen::Vector3d& v_ref) const;
  bool a_finished(Track& tr, const GuidanceEvent& ev, const SuperEllipsoid& J, const Eigen::Vector3d& p) const;
  GuidanceOptions opt_;
  std::vector<SuperEllipsoid> env_, judge_;
  std::vector<Track> track_;
  std::vector<GuidanceEvent> events_;
  Eigen::Vector3d active_a_ = Eigen::Vector3d::Zero();
};

// Eq. 18 alone (exposed for tests): the desired axis and sign for judgment set `judge`,
// intersection point p1 and reference velocity v1 there. Fills axis, sign, L, direction_a.
void guidance_direction(const SuperEllipsoid& judge, const Eigen::Vector3d& p1, const Eigen::Vector3d& v1,
                        double beta, GuidanceEvent& ev);

}  // namespace fg

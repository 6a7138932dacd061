// Planned force guidance: fg-hocbf's default (`--guidance plan`), beyond the paper.
//
// The paper's guidance (guidance.hpp, `--guidance paper`) reacts when the reference meets a
// judgment set (eqs. 15-17), picks an axis by eq. 18's proxy score, pushes with a fixed bound
// (eq. 19) until p2 and each super-ellipsoid decides alone. This filter is offline: the whole
// reference is known before the first step, so the detour is planned from the geometry instead.
//  1. Conflicts. On a time grid (grid_step) the reference pose - the tip and the bodies rigid
//     with the tool (the endoscope; on the Franka also link 7 and the flange, at the start
//     orientation turned by the smallest rotation to the reference's tool axis when it has one,
//     as the controller turns it; else held fixed) - is tested against the envelope grown by each body's radius + margin,
//     exactly along each body's axis segment (its smallest sigma, segment_sigma.hpp).
//     A maximal run of conflicting grid times is a conflict; its window is [first - lead,
//     last + tail]. Conflicts whose windows, transitions included, overlap are merged: one
//     detour per obstacle however many super-ellipsoids envelope it (one blade = one obstacle;
//     a cascade whose gaps are too short to return in between = one obstacle).
//  2. Side and size (eq. 18 asks "which way round is shortest"; here it is measured). For each of
//     `directions` unit vectors d perpendicular to the reference's mean direction over the
//     window, the smallest shift s (a march by offset_step, then bisection to offset_tolerance)
//     such that the shifted poses p_ref(t) + s d over the window are clear of EVERY grown set:
//     the other super-ellipsoids of the same blade and those of the neighbouring blades count,
//     so the chosen side is open. The smallest s wins (the nearer open rim).
//  3. Profile. o(t) = 0 outside detours; per detour a quintic smoothstep S(u) = 10u^3 - 15u^4 +
//     6u^5 (zero velocity and acceleration at both ends, so o is C2) from 0 to s d over T before
//     the window, s d held over it, back to 0 over T after it, with
//     T = max(min_transition, sqrt(10/sqrt(3) s / lateral_accel)) (10/sqrt(3) s / T^2 is the
//     quintic's peak acceleration). Two detours too close to return to 0 in between are joined by
//     one transition from the first shift to the second over the gap (it needs at least
//     min_transition and the time its own size asks; closer than that they are merged into one
//     detour and planned again over the joined window). A joined transition that conflicts is
//     first replanned with the second shift chosen for |shift| + |shift - first shift|, then,
//     if it still conflicts, the two are merged. The planned path is checked on the grid,
//     transitions included; a detour whose transition conflicts gets a window one transition
//     longer on that side and is planned again (at most max_replans rounds).
//  4. Force. F_guide = K o + D do/dt + Lambda d2o/dt2, added to F_no (eq. 20): F'_no =
//     K (p_ref + o - p) + D (v_ref + do/dt - v) + Lambda d2o/dt2, the PD tracks the planned
//     detour, with the detour's own acceleration fed forward through the tip's operational-space
//     inertia Lambda = B^-1 (robot.hpp): without it the Franka's tip (about 3 kg at K = 400,
//     D = 40: damping ratio ~0.6) overshot a 7.8 cm shift by 7.5 mm on simulation 2. F_a's role (towards the open rim,
//     its size scaled to how far the rim is, ending once the rim is passed) and F_b's (back to
//     the reference, without the overshoot of a step) are the rise and the fall of o.
//     The plan's clock waits for the tip (closed loop): o is evaluated at
//     t_e = min(t, tau_tip + lead), tau_tip = the grid time of the planned path point nearest the
//     tip (searched forward from the last one, so it never decreases). A tip held back by a
//     barrier keeps its shift until it has passed, instead of being pulled back onto the face
//     when the reference's clock says the detour is over.
//  5. Targets are pinned (PlanPin: an inspection target's plan time): the offset is exactly zero
//     at every pin, so the guided nominal is the reference there (the guidance may detour between
//     targets, never moves one). After 1-4, a detour whose profile would be non-zero at a pin is
//     cut: a rise that would start before the pin starts at it, a fall that would end after it
//     ends at it (each compressed down to min_transition; shorter than that, the hold is
//     shortened instead), a joined transition across a pin becomes a fall to zero and a rise,
//     and a hold across a pin is split into a detour ending before it and one starting after it
//     (a part left with no hold is dropped: open = false); a detour whose conflict contains the
//     pin (the reference conflicts at the target: a blocked target) is dropped. Each such detour
//     records the target and what was done (PlannedDetour::target_cut, cut); the cut parts are
//     not replanned, their residual conflicts are counted, and the barrier rows keep the
//     clearance there. (The splits of 6 keep o = 0 at a pin: a piece ending there ends at 0.)
//  6. Rests. Where the reference comes to rest (a grid point whose speed is below rest_speed, the
//     slowest of each such run: the junction of two rest-to-rest moves, where a dwell may be
//     inserted), a transition under way (after 1-5) is split into two quintics meeting there at
//     rest (do/dt = d2o/dt2 = 0) at the offset it had: the planned path stands still when the
//     reference does, so a dwell inserted at a rest holds a point of the planned path with
//     nothing in motion. Before, the offset froze there mid-transition at its full rate (a step
//     of the nominal's velocity) and the tip overshot. Measured in docs/inspection.md.
// The QP's barrier and limit rows are unchanged: the plan moves the nominal only, safety never
// depends on it. A conflict with no open side within max_offset gets no detour (recorded).
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "geometry/superellipsoid.hpp"

namespace fg {

struct GuidancePlanOptions {
  double grid_step = 0.005;       // s, planning grid
  // m, kept beyond each body's grown sets by the planned poses. 0: the barrier rows keep the
  // clearance, and the check is exact along each body's segment (no sampling gap to cover).
  double margin = 0.0;
  double lead = 0.15;             // s, the shift is complete this long before the conflict
  double tail = 0.15;             // s, and held this long after it
  // m/s^2, peak acceleration of the offset's transitions (lower: longer, flatter transitions).
  double lateral_accel = 0.5;
  double min_transition = 0.3;    // s, shortest transition
  double max_offset = 0.25;       // m, largest shift searched
  double offset_step = 0.002;     // m, march step of the shift search
  double offset_tolerance = 2e-4; // m, bisection tolerance
  int directions = 32;            // candidate directions (evenly spaced around the path)
  int max_replans = 6;
  double rest_speed = 5e-4;       // m/s, the reference is at rest below this (6 above; 0: off)
};

// A body rigid with the tip at the fixed tool orientation: the segment [a, b] (m, relative to
// the tip, base frame) and every point within radius of it. The tip itself is a = b = 0.
struct PlanBody {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

// An inspection target in plan time: the planned offset is zero at t (5 above).
struct PlanPin {
  int id = 0;      // the target's id (Reference::target)
  double t = 0.0;  // s, plan time
};

struct PlannedDetour {
  double conflict_begin = 0.0, conflict_end = 0.0;  // s: the reference pose conflicts (grid)
  double hold_begin = 0.0, hold_end = 0.0;          // s: the full shift is held
  double rise = 0.0, fall = 0.0;                    // s: transition durations before / after
  Eigen::Vector3d offset = Eigen::Vector3d::Zero(); // m, the shift s d (0 when no open side)
  double shift = 0.0;                               // m, |offset|
  double opposite_shift = -1.0;                     // m, the smallest shift on the other half
                                                    // of the directions (-1: none open)
  int superellipsoid = -1;                          // the most penetrated at the conflict
  int merged = 1;                                   // conflicts merged into this detour
  bool joined_next = false;                         // goes straight to the next detour's shift
  bool prefers_previous = false;                    // replanned for a short joined transition
  bool open = false;                                // a clear shift was found
  int target_cut = 0;                               // a target (id) cut this detour (5 above); 0: none
  std::string cut;                                  // what it did: "rise shortened", "fall shortened",
                                                    // "hold shortened", "split", "dropped ..." 
};

class GuidancePlan {
 public:
  GuidancePlan() = default;
  // envelope: as given (not grown); times/positions: the reference on the planning grid
  // (uniform step, at least two points); bodies: PlanBody list (the tip first); pins: the targets
  // (5 below); rotations: per grid point, the turn of the tool from its start orientation (the
  // bodies' a, b are given at the start; empty: the orientation is held).
  GuidancePlan(const std::vector<SuperEllipsoid>& envelope, const std::vector<double>& times,
               const std::vector<Eigen::Vector3d>& positions, const std::vector<PlanBody>& bodies,
               const GuidancePlanOptions& opt = {}, const std::vector<PlanPin>& pins = {},
               const std::vector<Eigen::Matrix3d>& rotations = {});
  // The planned offset o(t) (m) and do/dt (m/s), base frame.
  void offset(double t, Eigen::Vector3d& o, Eigen::Vector3d& od) const;
  // ... and d2o/dt2 (m/s^2).
  void offset(double t, Eigen::Vector3d& o, Eigen::Vector3d& od, Eigen::Vector3d& odd) const;
  // The plan's clock t_e for the tip at p at time t (see 4 above); cursor: the grid index of
  // tau_tip, 0 before the first call, advanced by the call.
  double clock(double t, const Eigen::Vector3d& p, std::size_t& cursor) const;
  const std::vector<PlannedDetour>& detours() const { return detours_; }
  // Grid times of the final planned path still in conflict (0 when every detour is open and
  // its transitions are clear).
  long residual_conflicts() const { return residual_; }

 private:
  struct Set {
    SuperEllipsoid se;
    int body = 0, source = 0;
    double reach = 0.0;  // bounding radius of the grown set
    double outside_d2 = 0.0;  // a body segment with scaled_segment_distance2 above it is outside
  };
  // The pose at grid point i (its tool rotation) with the tip at p.
  bool pose_conflicts(std::size_t i, const Eigen::Vector3d& p, int* which = nullptr) const;
  // Every grid point i0, i0 + stride, ... and i1 clear of every grown set at the shift.
  // hint: a grid index tried first (updated to the last failing one); per thread.
  bool window_clear(std::size_t i0, std::size_t i1, const Eigen::Vector3d& shift, std::size_t stride = 1,
                    std::size_t* hint = nullptr) const;
  // prefer: choose the shift minimising |shift| + |shift - *prefer| instead of |shift|.
  void plan_detour(PlannedDetour& d, const Eigen::Vector3d* prefer = nullptr) const;
  void build_profile();
  std::vector<PlannedDetour> find_conflicts() const;
  void join_and_grow(std::vector<PlannedDetour>& raw);
  void apply_pins();  // 5
  bool cut_at_pin(std::size_t k, double m, int id);
  void split_hold(std::size_t k, double m, int id);
  void release(std::size_t k);
  void unjoin_previous(std::size_t k);
  std::size_t next_open(std::size_t k) const;  // detours_.size() when none
  std::size_t prev_open(std::size_t k) const;
  void find_rests();      // 6
  void split_at_rests();
  std::vector<double> rests_;
  std::size_t index(double t) const;
  struct Piece {  // o = a + (b - a) S((t - t0) / (t1 - t0)) on [t0, t1]
    double t0, t1;
    Eigen::Vector3d a, b;
  };
  std::vector<Piece> pieces_;  // sorted, disjoint
  std::vector<Eigen::Vector3d> planned_;  // p_ + o on the grid

  GuidancePlanOptions opt_;
  std::vector<double> t_;
  std::vector<Eigen::Vector3d> p_;
  std::vector<PlanBody> bodies_;
  std::vector<PlanPin> pins_;
  std::vector<Eigen::Matrix3d> rotations_;
  std::vector<Set> sets_;
  std::vector<PlannedDetour> detours_;
  long residual_ = 0;
};

// S(u) = 10u^3 - 15u^4 + 6u^5 and S'(u) (exposed for tests).
double smoothstep5(double u);
double smoothstep5_rate(double u);
double smoothstep5_accel(double u);

}  // namespace fg

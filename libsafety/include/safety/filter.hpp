// The safety filter of section IV: simulates a robot tracking a reference under FG-HOCBF,
// classical HOCBF, or APF, at a fixed control rate, and records the safe trajectory.
//
// Per control period k (t_k = t_0 + k / rate, F held constant over the period):
//   F_no  = K (p_r - p) + D (v_r - v)                                   (eq. 20)
//   fg-hocbf: F'_no = F_no + the guiding force: guidance_mode plan (default, guidance_plan.hpp:
//             K o + D do/dt of the planned detour o) or paper (F_a + F_b, guidance.hpp)
//   hocbf: F'_no = F_no
//   F_safe = argmin 1/2 ||F - F'_no||^2  (the squared norm; same minimiser as eq. 21's norm)
//            s.t. one HOCBF row per super-ellipsoid (barrier.hpp), |F_i| <= force_limit
//   apf: F = clamp(F_no + F_rep, +-force_limit), no QP (apf.hpp)
// Speed row (CBF of relative degree 1 on h_v = speed_limit^2 - |v|^2, linear in F):
// -2 v.(drift + B F) >= -speed_gain h_v. It keeps guided motions within the Franka's joint
// velocity limits (docs/filter.md).
// Barriers act on the clearance sets (barrier.hpp offset_superellipsoid) of the envelope.
// Sampled-data margin of row i at step k: margin_gain * |psi2_i(x_k; F_{k-1}) -
// psi2_i(x_{k-1}; F_{k-1})| + margin_floor, the change of psi2 over the last period under the
// held decision (0 at the first step): barrier_row_builder.hpp, the one builder of every barrier
// row; barrier.hpp for why.
// Infeasible QP (the barrier rows and the force box conflict): the relaxed QP with one slack
// s >= 0 on every barrier row (rows scaled to unit norm in F, so s is in N),
// min 1/2||F - F'||^2 + 1/2 slack_penalty s^2, force box kept hard (always feasible),
// is solved instead and the step is counted and reported as infeasible (never silent).
//
// The controller (controller.hpp) computes the command of each period, the robot applies it.
// On the Franka (FrankaRobot) the decision is the joint torque instead (src/franka_controller.hpp,
// docs/filter.md): one QP, min 1/2 (tau - tau_nom)^T M^-1 (tau - tau_nom) with tau_nom the
// controller's torque for F'_no, subject to the same tip rows and speed row mapped to tau, the
// whole-body rows (whole_body_rows.hpp) and the joint-limit rows (joint_limit_rows.hpp); the
// torque box replaces the force box (force_limit applies to the point robot and to apf only).
// Every reference row is first checked for reach by IK; the arm starts at rest holding g(q0).
// An infeasible torque QP is relaxed in tiers, the barrier rows first and the physical limits
// last (franka_controller.hpp); apf's torque goes through the joint-limit rows. run_filter_retimed
// (retime.hpp) re-runs the filter with the reference's clock slowed where a run needed a
// relaxation or broke a limit.
//
// Dwells (grid steps over which the reference does not move) are taken out of fg-hocbf's plan
// (src/filter_guidance.hpp MovingTime): the plan's clock stands still during a dwell.
// Inspection targets (Reference::target, or the last row): FilterResult::targets, judged by
// compute_metrics (metrics.hpp).
// The reference is resampled at the control rate: linear interpolation of position; velocity
// from its vx,vy,vz columns (linearly interpolated) or, without them, from central differences
// at the reference's own samples (one-sided at the ends), linearly interpolated.
// h_min of a sample is the smallest sigma over the envelope AS GIVEN (not clearance-grown).
// Between samples, the tip path is the cubic Hermite curve through (p, v) at both ends (exact
// for the point robot's constant acceleration) evaluated at check_substeps points; its
// smallest sigma is h_min_between of the period ending at that sample.
// Safety verdict: a point enters super-ellipsoid i when sigma_i < -sigma_tolerance(se_i, p)
// (barrier.hpp: the rounding resolution of sigma there, ~1e-11 for the paper's plates), at the
// samples and at the between-sample points alike; sigma in [-tol, 0) is on the surface.
#pragma once
#include <Eigen/Core>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "geometry/superellipsoid.hpp"
#include "formats/trajectory_csv.hpp"
#include "safety/apf.hpp"
#include "safety/barrier.hpp"
#include "safety/guidance.hpp"
#include "safety/guidance_plan.hpp"
#include "safety/joint_limit_rows.hpp"
#include "safety/nominal.hpp"
#include "safety/qp.hpp"
#include "safety/robot.hpp"
#include "safety/whole_body_rows.hpp"

namespace fg {

// The most control steps one run_filter call simulates: 500,000 (8.3 min at 1 kHz, about 150 MB of
// samples), so that the written CSV (up to 36 columns on the Franka: 18M values) stays within
// what the project's CSV readers take back (formats/trajectory_csv.hpp: 1M rows, 20M values);
// a longer reference is refused as input before anything is allocated.
inline constexpr long kMaxFilterSamples = 500000;

enum class FilterMethod { fg_hocbf, hocbf, apf };
// fg-hocbf's guiding force: plan (guidance_plan.hpp, the default) or paper (eqs. 15-19, guidance.hpp).
enum class GuidanceMode { plan, paper };
const char* to_string(GuidanceMode m);
GuidanceMode parse_guidance_mode(const std::string& s);  // throws std::invalid_argument
const char* to_string(FilterMethod m);
FilterMethod parse_filter_method(const std::string& s);  // throws std::invalid_argument
// How the Franka's nominal torque carries the task-space force F'_no (franka_robot.hpp):
//   paper:     eq. 20's force through the task-space controller, tau = J_p^T F'_no + tau_task
//              (the paper's point-mass PD on the arm as it is; the tip's inertia, the joint
//              friction and the orientation PD's coupling make it lag a moving reference);
//   decoupled: FrankaRobot::decoupled_command: the same F'_no and the reference's acceleration
//              through 6-D operational-space inverse dynamics, so the tip's closed loop is
//              xdd = a_ref + B F'_no (docs/filter.md, "Tracking").
// The QP's rows do not depend on it; only the nominal torque the QP stays closest to does.
enum class Tracking { paper, decoupled };
const char* to_string(Tracking m);

// The reference clock's re-timing on the Franka (retime.hpp run_filter_retimed): when a run's
// QP needed a relaxation or its written columns break a limit, the run is made again with the
// reference's clock slowed around the first such time, and stopped before it when slowing does
// not help.
struct RetimeOptions {
  bool enabled = true;
  int max_runs = 8;          // filter runs in all (the first with the reference as given)
  double factor = 0.5;       // each re-timing multiplies the clock rate around the event by this
  double min_rate = 1.0 / 32.0;  // no slower than this: stop instead
  double lead = 0.3;         // s of reference time slowed before the event (and the stop's distance before it)
  double tail = 0.2;         // s of reference time slowed after it
  double rate_slope = 2.0;   // 1/s: |d(ds/dt)/dt| at most this (cosine ramps)
  double settle = 0.5;       // s the arm is given to come to rest after a stop
};

struct FilterOptions {
  FilterMethod method = FilterMethod::fg_hocbf;
  double rate = 1000.0;      // Hz, control rate (the Franka's 1 kHz)
  NominalOptions nominal;    // eq. 20 gains
  BarrierOptions barrier;    // form (sigma | radial), alpha1, alpha2
  GuidanceMode guidance_mode = GuidanceMode::plan;
  GuidanceOptions guidance;   // eqs. 15-19 (guidance_mode paper)
  GuidancePlanOptions plan;   // guidance_mode plan
  ApfOptions apf;
  // m, kept between the tip and the envelope (barrier.hpp offset_superellipsoid). < 0: automatic,
  // the tool radius plus the bodies' clearance (whole_body.tool_radius + whole_body.clearance) on
  // the Franka, so that the shaft's surface at the tip keeps the same clearance; 0 on the point robot.
  double clearance = -1.0;
  // Franka only (ignored for the point robot): whole-body rows (tool shaft, links 1-7) and
  // joint-limit rows in the same QP (whole_body_rows.hpp, joint_limit_rows.hpp).
  WholeBodyOptions whole_body;
  // Franka only: the start configuration (rad, 7 values; empty: IK at the first row, the tool
  // vertical or along the first row's axis). Its tip must be within 1 mm of the first row.
  JointVector start_q;
  JointLimitOptions joint_limits;
  Tracking tracking = Tracking::paper;  // Franka only, see Tracking
  // N/s, Franka only: the guiding force of eqs. 18-19 (F_a + F_b) enters the nominal through a
  // rate limit of this many N per second, so that it ramps on and off instead of stepping when
  // F_a ends or F_b starts and stops. 0: off (the force as guidance.hpp gives it).
  double guide_slew = 400.0;
  // m: a target is reached when the tip stays this close to it over its whole dwell (the last
  // row, without a target column); the task is done when every target is reached.
  double goal_tolerance = 0.001;
  double force_limit = 100.0;            // N, |F_i| <= force_limit per axis (point robot, apf)
  double speed_limit = 0.5;              // m/s, tip speed kept below by a CBF row (0: off), see above
  double speed_gain = 20.0;              // 1/s, its class-K gain
  double margin_gain = 2.0;              // sampled-data margin, see above
  double margin_floor = 0.2;             // added to the margin (units of psi2): in steady state
                                         // h >= margin_floor / (a1 a2) (9e-4 at the defaults), which
                                         // absorbs the model error of the held force (docs/filter.md).
  double slack_penalty = 1e4;            // relaxed QP weight on the slack (rows scaled to unit norm: N)
  double max_speed = 1.7;                // m/s: reference speeds above it are rejected (Franka limit)
  int check_substeps = 10;               // between-sample resampling points per period
  // The samples' verification (the tip's figures above, the whole-body check) on a second
  // thread beside the control loop; false: inline, after each step's state. The same results
  // either way (it does not feed the control; filter.cpp SampleVerifier).
  bool verify_thread = true;
  RetimeOptions retime;                  // run_filter_retimed only (run_filter ignores it)
  std::function<void(double)> progress;  // optional, called with the fraction done
};

struct FilterSample {
  double t = 0.0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();  // tip (m, m/s)
  Eigen::Vector3d p_ref = Eigen::Vector3d::Zero(), v_ref = Eigen::Vector3d::Zero();
  Eigen::Vector3d force = Eigen::Vector3d::Zero();    // applied over the next period (N); on the
                                                      // Franka (torque QP) the nominal F'_no
  Eigen::Vector3d nominal = Eigen::Vector3d::Zero();  // F'_no (N)
  double h_min = 0.0;                                 // min sigma over the envelope at p
  // m: a lower bound on the tip's distance to the envelope as given, min_i (g_i - 1) s_min_i with
  // g_i the gauge (sigma_i + 1)^(1/2n) (1/s_min-Lipschitz; negative: inside)
  double tip_clearance = std::numeric_limits<double>::infinity();
  int h_argmin = 0;                                   // which super-ellipsoid
  double h_min_between = 0.0;  // min sigma on the period ending here (= h_min at k = 0)
  bool enters = false;         // some sigma_i < -sigma_tolerance at this sample or on the period
  double enter_depth = 0.0;    // the most negative such sigma_i (0 when !enters)
  int enter_superellipsoid = -1;
  bool infeasible = false;  // relaxed QP used
  // joint state (empty for the point robot). tau: the torque commanded over [t, t + dt)
  // (gravity included); the last sample repeats the one before it.
  JointVector q, dq, tau;
  // Whole-body figures (Franka with whole_body.enabled; else +inf / -1): the smallest sigma of
  // the radius-grown envelope over every body capsule's axis (whole_body_rows.hpp), and which.
  double h_body_min = std::numeric_limits<double>::infinity();
  int body_argmin = -1;
  bool body_inside = false;  // some capsule axis point inside its grown set (beyond rounding)
  int body_inside_capsule = -1, body_inside_superellipsoid = -1;
  double body_inside_sigma = 0.0;
};

// One row the Franka's torque QP relaxed at one step (franka_controller.hpp: the order in which
// rows are relaxed): the row's name ("barrier[0]", "link7a/superellipsoids[1]", "jerk-max[joint
// 7]"), by how much its unit-scaled form was violated (N m) and the relaxation tier (1: barrier,
// speed and body rows; 2: also the q and dq rows; 3: every row but the torque box).
struct RowRelaxation {
  double t = 0.0;  // s
  std::string row;
  double amount = 0.0;  // N m
  int tier = 0;
};

// The reference clock's re-timing (retime.hpp): the written run's reference is the given one
// with its clock slowed (ds/dt in (0, 1]) over `intervals` and, when slowing did not help, stopped.
struct RetimeInterval {
  double begin = 0.0, end = 0.0;  // s, written time where ds/dt < 1
  double min_rate = 1.0;          // the smallest ds/dt in it
};
struct RetimeSummary {
  bool enabled = false;   // the run went through run_filter_retimed with re-timing on
  int runs = 1;           // filter runs made (1: the reference as given)
  double delay = 0.0;     // s: written duration less the reference's (the reference part reached)
  std::vector<RetimeInterval> intervals;
  bool stopped = false;   // the run ends early with a stop (the reference clock braked to rest)
  double stop_t = -1.0;   // s: written time the reference came to rest
  double stop_reference_t = -1.0;  // s: the reference time it rests at
  std::string stop_reason;
};

// An inspection target of the reference (Reference::target; without that column, the last row).
struct TargetSpec {
  int id = 1;                                            // k of the target column
  Eigen::Vector3d position = Eigen::Vector3d::Zero();    // m, base frame
  double t_first = 0.0, t_last = 0.0;                    // s: its rows (the dwell)
  bool inside_grown = false;  // inside the tip's barrier set (the envelope grown by the clearance)
  bool cut_off = false;       // the run stopped before the reference got to it (retime.hpp)
};

struct FilterResult {
  std::vector<FilterSample> samples;
  std::vector<GuidanceEvent> events;    // guidance_mode paper
  std::vector<PlannedDetour> detours;   // guidance_mode plan
  long plan_residual = 0;               // GuidancePlan::residual_conflicts()
  // guidance_mode plan: one line per detour a target cut short, split or dropped (the guidance
  // never moves a target; guidance_plan.hpp 5), for the report and stderr
  std::vector<std::string> plan_notes;
  std::vector<double> qp_seconds;    // wall time per QP solve (timing only: never in CSV or report)
  std::vector<double> step_seconds;  // wall time per control step (filter, model update, checks)
  std::vector<double> control_seconds;  // the same less the simulated plant (the Franka's integrator, the point robot's step)
  double loop_cpu_seconds = 0.0;      // the control loop's CPU time on its thread (no preemption, no I/O)
  double verify_cpu_seconds = 0.0;    // the samples' verification's CPU time (its thread, or inline: in the loop's)
  double verify_wait_seconds = 0.0;   // wall time the loop waited at its end for the verification to finish
  double run_wall_seconds = 0.0;      // wall time from the loop's start to the verification's end
  long qp_solves = 0, infeasible_steps = 0, qp_max_iterations = 0;
  double first_infeasible_t = -1.0;
  std::string robot;
  std::vector<std::string> infeasible_reasons;  // the first few, "t = ...: rows ... conflict"
  // Franka torque QP: every row relaxed at an infeasible step, the first kMaxRelaxationsListed,
  // and how many there were in all (relaxed_rows) with the largest amount per tier.
  std::vector<RowRelaxation> relaxations;
  long relaxed_rows = 0;
  double relaxed_max[4] = {0.0, 0.0, 0.0, 0.0};  // N m, index = tier (0 unused)
  static constexpr std::size_t kMaxRelaxationsListed = 20;
  RetimeSummary retime;
  // Joint limit margins (smallest over the run; negative = violated), for robots that have
  // joint limits (the Franka: FrankaRobot::margins()).
  bool has_joint_limits = false;
  double position_margin = 0.0, velocity_margin = 0.0, torque_margin = 0.0;  // rad, rad/s, N m
  int position_joint = 0, velocity_joint = 0, torque_joint = 0;              // 0-based
  double position_t = 0.0, velocity_t = 0.0, torque_t = 0.0;                 // s
  long clamped_steps = 0;  // Franka steps whose torque was clamped (affine model broken)
  // Franka: the body capsule names (index = FilterSample::body_argmin), the limits the verdict
  // checks (panda.md 3: q_min, q_max, dq_max, ddq_max, jerk_max, tau_max, taudot_max), the
  // torque held before t0 (g(q0), at rest), and pairs whose row started outside C1 (late).
  std::vector<std::string> body_names;
  std::vector<double> body_min;                // per capsule: smallest sigma over the run (+inf: never evaluated, > 0)
  std::vector<long> body_inside_samples;       // per capsule: samples with it inside its grown set there or on the period ending there
  // per capsule: the smallest over the run of a certified lower bound (m) on its surface's distance
  // to the envelope as given (whole_body_rows.hpp BodyCheck::capsule_clearance, at the samples)
  std::vector<double> body_clearance;
  std::vector<double> body_first_inside_t;     // per capsule (-1: never): a sample's t, or a between-sample point's
  // per capsule: the same bound at and between the samples, over the bodies' joint-space motion
  // between them (sample_verifier.hpp BodyVerifier); <= body_clearance
  std::vector<double> body_clearance_between;
  // per capsule: the same distance computed exactly (GJK's certified lower bound, to 1e-10 m; the
  // axis against the envelope as given, less the radius) at the sample where body_clearance was
  // smallest, and that sample's t (s)
  std::vector<double> body_clearance_exact, body_clearance_exact_t;
  std::vector<long> body_inside_between;  // per capsule: periods with a between-sample point inside, their closing sample not
  std::vector<int> body_first_inside_superellipsoid;    // per capsule: where it was first inside (-1: never)
  JointVector q_min, q_max, dq_max, ddq_max, jerk_max, tau_max, taudot_max, tau_before;
  long late_rows = 0;
  std::string first_late;
  double clearance = 0.0;  // the tip clearance used (m)
  double gain_ramp_time = 0.0;  // Franka: FrankaRobotOptions::gain_ramp_time of the run (s)
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();  // last reference point
  std::vector<TargetSpec> targets;                 // in the order of their first rows
};

// Empty, or a caution for these options on these super-ellipsoids: the paper guidance and eq.
// 15's sigma as a barrier were made for rounded shapes. On the Fig. 7 plates with envelopes of
// n > 4 (near-box, fg-fit --max-exponent) the paper guidance needed torque QP relaxations and
// the sigma tip rows stalled the tip (docs/guidance.md).
std::string near_box_caution(const std::vector<SuperEllipsoid>& envelope, const FilterOptions& opt);

// Runs the filter. For the Franka, every reference row is first checked by IK
// (FrankaRobot::reachable): an unreachable one is an InputError, as is a start pose with a
// body capsule inside its grown set. envelope: the super-ellipsoids (validated); ref: the reference (t strictly
// increasing, finite; at least 2 rows); name: the reference's display name for messages.
// Throws InputError ("<name>: row k: ...") for a NaN, non-increasing t, a speed above
// max_speed, a first point inside an envelope (sigma < 0) or inside a clearance set; the robot's
// reset() throws InputError for an unreachable start. std::invalid_argument for bad options.
FilterResult run_filter(const std::vector<SuperEllipsoid>& envelope, const Reference& ref,
                        const std::string& name, Robot& robot, const FilterOptions& opt = {});

// The output table of formats/README.md: t,x,y,z,vx,vy,vz,xr,yr,zr,h_min, then q1..q7, dq1..dq7,
// tau1..tau7 when the robot has joints, then h_body_min,body when the whole body was checked
// (body = index into FilterResult::body_names).
Table filter_table(const FilterResult& r);

}  // namespace fg

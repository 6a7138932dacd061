// Trajectory metrics of a filter run (fg-filter's report), all from FilterResult samples:
// - detour length: max over samples of |p(t) - p_ref(t)| (how the paper's Fig. 7 reports it),
//   and when; RMS and max tracking error (the max equals the detour length by this definition);
// - extra path length: length of the safe polyline minus that of the resampled reference (m);
// - smoothness: the lateral deviation e_lat = e - (e.u) u, e = p - p_ref, u the unit
//   reference velocity (e itself where the reference is at rest); its peak (m), and its
//   reversals: the times its direction, over the samples with |e_lat| >= reversal_threshold
//   (5 mm), turns by more than 90 degrees from the direction last counted (the first such
//   sample starts it) - a swing from one side of the reference to the other;
// - min sigma over the run at samples (where, when, which super-ellipsoid) and between samples;
// - joint limit margins (robots with joint limits only);
// - QP statistics: solves, infeasible steps and reasons;
// - wall-clock figures (QP median/max solve time, step median): timing_json only, never in the
//   CSV or the report, which stay byte-identical across runs;
// - every guidance event.
#pragma once
#include <nlohmann/json.hpp>

#include "safety/filter.hpp"

namespace fg {

struct Metrics {
  double detour_length = 0.0, detour_t = 0.0;                                 // m, s
  double rms_error = 0.0, max_error = 0.0;                                    // m
  double path_length = 0.0, reference_length = 0.0, extra_path_length = 0.0;  // m
  double peak_lateral = 0.0, peak_lateral_t = 0.0;                            // m, s
  long lateral_reversals = 0;
  static constexpr double reversal_threshold = 0.005;                         // m
  double min_sigma = 0.0, min_sigma_t = 0.0;
  Eigen::Vector3d min_sigma_p = Eigen::Vector3d::Zero();
  int min_sigma_superellipsoid = 0;
  double min_sigma_between = 0.0;  // including the finer resampling between samples
  // Samples whose point or period enters the envelope beyond the rounding tolerance
  // (FilterSample::enters, filter.hpp), and the first of them.
  long entering_samples = 0;
  double enter_t = -1.0, enter_depth = 0.0;
  int enter_superellipsoid = -1;
  bool safe = true;  // collision_free && within_limits

  // The verdict, three separate answers; fg-filter exits 1 when any is false.
  // collision_free: the tip never enters the envelope (above) and no body capsule's axis enters
  //   its radius-grown set at a sample (FilterResult::body_inside_samples), and no whole-body row
  //   started outside its safe set (late_rows).
  // within_limits: every worst ratio below is <= 1. Ratios, by finite differences of the written
  //   columns at the control period dt (the arm at rest before t0, holding tau_before):
  //   q: max |q - mid| / half-range; dq: max(|dq|, |q(k+1) - q(k)| / dt) / dq_max;
  //   ddq: |dq(k+1) - dq(k)| / dt / ddq_max (dq(-1) = 0); jerk: |ddq(k+1) - ddq(k)| / dt / jerk_max
  //   (ddq(-1) = 0); tau: |tau| / tau_max; dtau: |tau(k) - tau(k-1)| / dt / taudot_max
  //   (tau(-1) = tau_before; the last row repeats the torque before it and is not a new command).
  //   Robots without joints: true, ratios 0.
  // task_done: |p(last) - goal| <= goal_tolerance.
  struct LimitRatio {
    double ratio = 0.0;
    int joint = -1;  // 0-based
    double t = 0.0;
  };
  // task_done: every target (FilterResult::targets) reached: the tip within goal_tolerance of it
  // at every sample of its dwell [t_first, t_last] (the sample nearest t_last when the dwell is
  // shorter than a period).
  struct TargetOutcome {
    int id = 1;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m
    bool reached = false;
    double closest = 0.0, closest_t = 0.0;  // m, s: the tip's smallest distance to it over the run
    double first_within_t = -1.0;           // s: first sample within the tolerance (-1: never)
    double dwell = 0.0, dwell_held = 0.0;   // s: its dwell, and the time of it within the tolerance
    // when missed: "inside the grown envelope" (the target is in the tip's barrier set), "blocked
    // on the way" (the tip stalled outside the tolerance: speed < 5 mm/s at the dwell's end), or
    // "time ran out" (still moving when the dwell ended), or "the run stopped before it"
    // (TargetSpec::cut_off)
    std::string reason;
  };
  std::vector<TargetOutcome> targets;
  bool collision_free = true, within_limits = true, task_done = true;
  LimitRatio q, dq, ddq, jerk, tau, dtau;
  double goal_distance = 0.0;  // m
  double tip_clearance = 0.0;  // m: the smallest FilterSample::tip_clearance
  long body_inside_samples = 0;
};

// goal_tolerance: m (the targets, task_done).
Metrics compute_metrics(const FilterResult& r, double goal_tolerance = 0.001);

// The JSON report: metrics, options summary and events (deterministic: no wall-clock figure).
nlohmann::json metrics_json(const Metrics& m, const FilterResult& r, const FilterOptions& opt);

// One line naming every failed part of the verdict ("unsafe trajectory: enters
// superellipsoids[0] at t = ...; link4 inside ...; breaks the dq limit: 1.02 x the limit
// (joint 4, t = ...); the QP was infeasible at 3 steps ...; task not done: ..."), or "" when
// collision_free, within_limits, the Franka's QP feasible at every step and (with_task)
// task_done. fg-filter exits 1 when it is not "".
std::string verdict_message(const Metrics& m, const FilterResult& r, bool with_task = true);
// The clearances in metres, 4 significant digits: "clearance tip 4.123 mm, bodies 1.234 mm (tool)"
// (certified lower bounds at the samples; bodies only when the whole body was checked).
std::string clearance_summary(const Metrics& m, const FilterResult& r);
// "task not done: target k missed (reason; closest ... m at t = ...)", or "" when task_done.
std::string task_message(const Metrics& m);

// Wall-clock figures of a run, in microseconds: qp_median_us, qp_max_us, qp_p99_us,
// step_median_us, step_max_us, steps, total_s (sum of step times, s), realtime_factor
// (simulated time / total_s). Not deterministic: for --timing only.
nlohmann::json timing_json(const FilterResult& r, double rate);

}  // namespace fg

// Trajectory metrics of a filter run (issue 5's report), all from FilterResult samples:
// - detour length: max over samples of |p(t) - p_ref(t)| (how the paper's Fig. 7 reports it),
//   and when; RMS and max tracking error (the max equals the detour length by this definition);
// - extra path length: length of the safe polyline minus that of the resampled reference (m);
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
  double min_sigma = 0.0, min_sigma_t = 0.0;
  Eigen::Vector3d min_sigma_p = Eigen::Vector3d::Zero();
  int min_sigma_superellipsoid = 0;
  double min_sigma_between = 0.0;  // including the finer resampling between samples
  // Samples whose point or period enters the envelope beyond the rounding tolerance
  // (FilterSample::enters, filter.hpp), and the first of them.
  long entering_samples = 0;
  double enter_t = -1.0, enter_depth = 0.0;
  int enter_superellipsoid = -1;
  bool safe = true;  // no sample enters and no joint limit broken
};

Metrics compute_metrics(const FilterResult& r);

// The JSON report: metrics, options summary and events (deterministic: no wall-clock figure).
nlohmann::json metrics_json(const Metrics& m, const FilterResult& r, const FilterOptions& opt);

// Wall-clock figures of a run, in microseconds: qp_median_us, qp_max_us, qp_p99_us,
// step_median_us, step_max_us, steps, total_s (sum of step times, s), realtime_factor
// (simulated time / total_s). Not deterministic: for --timing only.
nlohmann::json timing_json(const FilterResult& r, double rate);

}  // namespace fg

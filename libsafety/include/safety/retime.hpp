// The reference clock's re-timing: the filter is offline, so when a run's torque QP needed a
// relaxation (franka_controller.hpp's tiers) or its written columns break one of panda.md's
// limits (metrics.hpp within_limits), the run is made again with the reference's clock slowed
// where that happened, and, when slowing does not help, with the reference braked to rest before
// it and the run ended there (a stop).
//
// The re-timed reference is p_r(s(t)), v_r(s(t)) ds/dt, sampled at the control rate, with the
// written t column at the control rate: s is the reference's own time and ds/dt = rho(s) in
// (0, 1], rho(s) = the smallest over the windows of w(s): w = f on a window [s_e - lead, s_e +
// tail] around an event at reference time s_e, 1 far from it, joined by half-cosine ramps of
// length (pi / 2)(1 - f) / rate_slope (reference time), so that |d rho / dt| <= rate_slope. A
// window's f is factor times rho(s_e) of the run that had the event. A stop is a window with f = 0
// from s_stop = s_e - lead on, joined by rho = sqrt(2 rate_slope (s_stop - s)) (the clock
// decelerates at rate_slope: at rest after at most 1 / rate_slope seconds): the reference comes
// to rest at s_stop, the run goes on for `settle` seconds and ends (FilterResult::retime.stopped).
// Runs, in order: the reference as given; one re-timing per run while the first event's
// rho(s_e) * factor >= min_rate and fewer than max_runs - 1 runs were made and the re-timed span
// stays within kMaxFilterSamples; else one stop run (again, earlier, while runs are left and the
// stop run itself has an event). The result is the last run's, with FilterResult::retime filled.
// Same inputs, same result; a run without any event is returned as run_filter gives it.
#pragma once
#include <string>
#include <vector>

#include "safety/filter.hpp"

namespace fg {

// run_filter (filter.hpp) with the re-timing above when opt.retime.enabled and the robot is the
// Franka; else run_filter alone. Throws as run_filter, and std::invalid_argument for bad
// RetimeOptions (max_runs < 1, factor or min_rate outside (0, 1), lead, tail or settle < 0,
// rate_slope <= 0).
FilterResult run_filter_retimed(const std::vector<SuperEllipsoid>& envelope, const Reference& ref,
                                const std::string& name, Robot& robot, const FilterOptions& opt);

// A slowing window in reference time (s): rate f on [begin, end].
struct RetimeWindow {
  double begin = 0.0, end = 0.0, rate = 1.0;
};

// rho(s) of the windows above (1 without any), for tests and the run's summary.
double retime_rate(const std::vector<RetimeWindow>& windows, double s, double rate_slope);

// The re-timed reference for `windows`, sampled at `rate` Hz from ref.t.front(), ending when s
// reaches ref.t.back(), or, when a window has rate 0 (a stop), once at rest (rho < 1e-3 or
// rho <= 2 rate_slope / rate, set to 0 from then on) and `settle` s
// later. s_out: the reference time of each row.
Reference retimed_reference(const Reference& ref, const std::vector<RetimeWindow>& windows, double rate,
                            double rate_slope, double settle, std::vector<double>& s_out);

}  // namespace fg

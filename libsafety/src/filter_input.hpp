// Private to libsafety: the filter's input checks and the reference's resampling at the
// control rate (filter.hpp).
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "formats/trajectory_csv.hpp"
#include "geometry/superellipsoid.hpp"
#include "safety/filter.hpp"

namespace fg {

// Throws std::invalid_argument for options run_filter cannot use.
void check_filter_options(const std::vector<SuperEllipsoid>& envelope, const FilterOptions& opt);

// Throws InputError ("<name>: row k: ...") for a reference the filter cannot follow: columns of
// different lengths, fewer than 2 rows, a non-finite value, t not strictly increasing, a speed
// above opt.max_speed, a first point inside the envelope (env) or inside a barrier set
// (barrier_sets, the envelope grown by `clearance` m).
void check_reference(const std::vector<SuperEllipsoid>& env, const std::vector<SuperEllipsoid>& barrier_sets,
                     const Reference& ref, const std::string& name, const FilterOptions& opt, double clearance);

// The reference at any time t (s): linear interpolation of position; velocity from the vx,vy,vz
// columns (linearly interpolated) or, without them, from central differences at the reference's
// own samples (one-sided at the ends), linearly interpolated. Queries in increasing t are O(1).
struct Resampler {
  const Reference& ref;
  std::vector<Eigen::Vector3d> vel;  // per reference row
  std::size_t seg = 0;
  explicit Resampler(const Reference& r) : ref(r), vel(r.t.size()) {
    const std::size_t n = r.t.size();
    auto P = [&](std::size_t i) { return Eigen::Vector3d(r.x[i], r.y[i], r.z[i]); };
    for (std::size_t i = 0; i < n; ++i) {
      if (r.has_velocity) {
        vel[i] = Eigen::Vector3d(r.vx[i], r.vy[i], r.vz[i]);
      } else {
        const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 == n ? i : i + 1;
        vel[i] = (P(b) - P(a)) / (r.t[b] - r.t[a]);
      }
    }
  }
  void at(double t, Eigen::Vector3d& p, Eigen::Vector3d& v) {
    while (seg + 2 < ref.t.size() && ref.t[seg + 1] <= t) ++seg;
    const double t0 = ref.t[seg], t1 = ref.t[seg + 1];
    const double u = std::clamp((t - t0) / (t1 - t0), 0.0, 1.0);
    p = Eigen::Vector3d(ref.x[seg] + u * (ref.x[seg + 1] - ref.x[seg]),
                        ref.y[seg] + u * (ref.y[seg + 1] - ref.y[seg]),
                        ref.z[seg] + u * (ref.z[seg + 1] - ref.z[seg]));
    v = vel[seg] + u * (vel[seg + 1] - vel[seg]);
  }
  // The reference's acceleration at t (m/s^2): the slope of the velocity at() interpolates, in
  // the segment of the last at() call; 0 outside it (before the first row, after the last).
  Eigen::Vector3d acceleration_at(double t) const {
    const double t0 = ref.t[seg], t1 = ref.t[seg + 1];
    if (!(t >= t0 && t < t1)) return Eigen::Vector3d::Zero();
    return (vel[seg + 1] - vel[seg]) / (t1 - t0);
  }
  // The tool axis at t (Reference::has_axis): the two rows' axes interpolated and normalised, in
  // the segment of the last at() call.
  Eigen::Vector3d axis_at(double t) const {
    const double t0 = ref.t[seg], t1 = ref.t[seg + 1];
    const double u = std::clamp((t - t0) / (t1 - t0), 0.0, 1.0);
    const Eigen::Vector3d a0(ref.ax[seg], ref.ay[seg], ref.az[seg]), a1(ref.ax[seg + 1], ref.ay[seg + 1], ref.az[seg + 1]);
    const Eigen::Vector3d a = a0 + u * (a1 - a0);
    return a.norm() > 1e-9 ? Eigen::Vector3d(a.normalized()) : a1;
  }
};


// The number of control periods of the run (the reference's span at opt.rate), within the
// run's memory bound (kMaxFilterSamples), checked before the cast to an integer.
long period_count(const Reference& ref, const FilterOptions& opt, const std::string& name);

// The inspection targets of the reference: one per id of its target column (in the order of their
// first rows), or the last row; inside_grown from the tip's barrier sets bset.
std::vector<TargetSpec> reference_targets(const Reference& ref, const std::vector<SuperEllipsoid>& bset);

}  // namespace fg

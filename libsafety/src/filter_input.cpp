#include "filter_input.hpp"

#include <cmath>
#include <stdexcept>

#include "formats/error.hpp"
#include "formats/io.hpp"
#include "safety/barrier.hpp"

namespace fg {

namespace {

std::string vec_str(const Eigen::Vector3d& p) {
  return "[" + format_double(p.x()) + ", " + format_double(p.y()) + ", " + format_double(p.z()) + "]";
}

}  // namespace

void check_reference(const std::vector<SuperEllipsoid>& env, const std::vector<SuperEllipsoid>& barrier_sets,
                     const Reference& ref, const std::string& name, const FilterOptions& opt, double clearance) {
  const std::size_t n = ref.t.size();
  if (ref.x.size() != n || ref.y.size() != n || ref.z.size() != n ||
      (ref.has_velocity && (ref.vx.size() != n || ref.vy.size() != n || ref.vz.size() != n)) ||
      (ref.has_axis && (ref.ax.size() != n || ref.ay.size() != n || ref.az.size() != n)) ||
      (!ref.target.empty() && ref.target.size() != n))
    throw InputError(name + ": columns have different lengths");
  if (n < 2) throw InputError(name + ": need at least 2 rows, got " + std::to_string(n));
  for (std::size_t i = 0; i < n; ++i) {
    auto row = [&] { return name + ": row " + std::to_string(i + 1) + ": "; };  // only on error
    bool finite = std::isfinite(ref.t[i]) && std::isfinite(ref.x[i]) && std::isfinite(ref.y[i]) &&
                  std::isfinite(ref.z[i]);
    if (ref.has_velocity)
      finite = finite && std::isfinite(ref.vx[i]) && std::isfinite(ref.vy[i]) && std::isfinite(ref.vz[i]);
    if (ref.has_axis) finite = finite && std::isfinite(ref.ax[i]) && std::isfinite(ref.ay[i]) && std::isfinite(ref.az[i]);
    if (!finite) throw InputError(row() + "value is not finite");
    if (i > 0) {
      const double dt = ref.t[i] - ref.t[i - 1];
      if (!(dt > 0.0))
        throw InputError(row() + "t not strictly increasing (" + format_double(ref.t[i]) + " after " +
                         format_double(ref.t[i - 1]) + ")");
      const Eigen::Vector3d d(ref.x[i] - ref.x[i - 1], ref.y[i] - ref.y[i - 1], ref.z[i] - ref.z[i - 1]);
      const double speed = d.norm() / dt;
      if (speed > opt.max_speed)
        throw InputError(row() + "jump the robot cannot follow: " + format_double(speed) +
                         " m/s since the previous row, above the " + format_double(opt.max_speed) +
                         " m/s Cartesian limit");
    }
    if (ref.has_velocity) {
      const double s = Eigen::Vector3d(ref.vx[i], ref.vy[i], ref.vz[i]).norm();
      if (s > opt.max_speed)
        throw InputError(row() + "velocity " + format_double(s) + " m/s above the " +
                         format_double(opt.max_speed) + " m/s Cartesian limit");
    }
  }
  const Eigen::Vector3d p0(ref.x[0], ref.y[0], ref.z[0]);
  for (std::size_t i = 0; i < env.size(); ++i) {
    const double s = env[i].sigma(p0);
    if (s < -sigma_tolerance(env[i], p0))  // on the surface within rounding is outside (filter.hpp)
      throw InputError(name + ": row 1: start point " + vec_str(p0) + " inside superellipsoids[" +
                       std::to_string(i) + "] (sigma = " + format_double(s) + ")");
    const double sc = barrier_sets[i].sigma(p0);
    if (sc < -sigma_tolerance(barrier_sets[i], p0))
      throw InputError(name + ": row 1: start point " + vec_str(p0) + " within the clearance " +
                       format_double(clearance) + " m of superellipsoids[" + std::to_string(i) + "]");
  }
}

void check_filter_options(const std::vector<SuperEllipsoid>& envelope, const FilterOptions& opt) {
  if (!(opt.rate > 0.0) || !std::isfinite(opt.rate))
    throw std::invalid_argument("run_filter: rate must be > 0");
  if (!(opt.force_limit > 0.0)) throw std::invalid_argument("run_filter: force limit must be > 0");
  if (!(opt.barrier.alpha1 > 0.0) || !(opt.barrier.alpha2 > 0.0))
    throw std::invalid_argument("run_filter: alpha1 and alpha2 must be > 0");
  if (!(opt.speed_limit >= 0.0) || !(opt.speed_gain > 0.0))
    throw std::invalid_argument("run_filter: speed limit must be >= 0 and its gain > 0");
  if (!(opt.margin_gain >= 0.0) || !(opt.margin_floor >= 0.0) || opt.check_substeps < 1 ||
      !(opt.slack_penalty > 0.0))
    throw std::invalid_argument("run_filter: margin gain/floor >= 0, check substeps >= 1, slack penalty > 0");
  if (envelope.empty()) throw std::invalid_argument("run_filter: empty envelope");
}

long period_count(const Reference& ref, const FilterOptions& opt, const std::string& name) {
  const double t0 = ref.t.front();
  const double span = (ref.t.back() - t0) * opt.rate;
  if (!(span <= double(kMaxFilterSamples)))
    throw InputError(name + ": the reference spans " + format_double(ref.t.back() - t0) + " s, " +
                     format_double(std::floor(span)) + " samples at " + format_double(opt.rate) +
                     " Hz: more than the limit of " + std::to_string(kMaxFilterSamples));
  return static_cast<long>(std::floor(span + 1e-9));
}

// The inspection targets of the reference: one per id of its target column, or the last row.
std::vector<TargetSpec> reference_targets(const Reference& ref, const std::vector<SuperEllipsoid>& bset) {
  std::vector<TargetSpec> out;
  const std::size_t n = ref.t.size();
  for (std::size_t i = 0; i < n; ++i) {
    const bool last_row = ref.target.empty() && i + 1 == n;
    const int k = ref.target.empty() ? (last_row ? 1 : 0) : ref.target[i];
    if (k == 0) continue;
    if (out.empty() || out.back().id != k || (i > 0 && !ref.target.empty() && ref.target[i - 1] != k)) {
      TargetSpec t;
      t.id = k;
      t.position = Eigen::Vector3d(ref.x[i], ref.y[i], ref.z[i]);
      t.t_first = ref.t[i];
      for (const auto& se : bset)
        if (se.sigma(t.position) < 0.0) t.inside_grown = true;
      out.push_back(t);
    }
    out.back().t_last = ref.t[i];
  }
  return out;
}

}  // namespace fg

#include "safety/metrics.hpp"

#include <algorithm>
#include <cmath>

namespace fg {

Metrics compute_metrics(const FilterResult& r) {
  Metrics m;
  if (r.samples.empty()) return m;
  double se2 = 0.0;
  m.min_sigma = r.samples.front().h_min;
  m.min_sigma_between = r.samples.front().h_min_between;
  m.min_sigma_p = r.samples.front().p;
  for (std::size_t k = 0; k < r.samples.size(); ++k) {
    const FilterSample& s = r.samples[k];
    const double e = (s.p - s.p_ref).norm();
    se2 += e * e;
    if (e > m.detour_length) {
      m.detour_length = e;
      m.detour_t = s.t;
    }
    if (s.h_min < m.min_sigma) {
      m.min_sigma = s.h_min;
      m.min_sigma_t = s.t;
      m.min_sigma_p = s.p;
      m.min_sigma_superellipsoid = s.h_argmin;
    }
    m.min_sigma_between = std::min(m.min_sigma_between, s.h_min_between);
    if (s.enters && m.entering_samples++ == 0) {
      m.enter_t = s.t;
      m.enter_depth = s.enter_depth;
      m.enter_superellipsoid = s.enter_superellipsoid;
    }
    if (k > 0) {
      m.path_length += (s.p - r.samples[k - 1].p).norm();
      m.reference_length += (s.p_ref - r.samples[k - 1].p_ref).norm();
    }
  }
  m.max_error = m.detour_length;
  m.rms_error = std::sqrt(se2 / static_cast<double>(r.samples.size()));
  m.extra_path_length = m.path_length - m.reference_length;
  m.safe = m.entering_samples == 0 &&
           (!r.has_joint_limits || (r.position_margin >= 0.0 && r.velocity_margin >= 0.0));
  return m;
}

nlohmann::json metrics_json(const Metrics& m, const FilterResult& r, const FilterOptions& opt) {
  using nlohmann::json;
  auto v3 = [](const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); };
  json j;
  j["format"] = "fghocbf.filter-report";
  j["version"] = 1;
  j["method"] = to_string(opt.method);
  j["robot"] = r.robot;
  j["rate"] = opt.rate;
  j["barrier"] = opt.barrier.form == BarrierForm::sigma ? "sigma" : "radial";
  j["alpha1"] = opt.barrier.alpha1;
  j["alpha2"] = opt.barrier.alpha2;
  j["clearance"] = opt.clearance;
  j["samples"] = r.samples.size();
  j["detour_length"] = m.detour_length;
  j["detour_t"] = m.detour_t;
  j["max_error"] = m.max_error;
  j["rms_error"] = m.rms_error;
  j["path_length"] = m.path_length;
  j["reference_length"] = m.reference_length;
  j["extra_path_length"] = m.extra_path_length;
  j["min_sigma"] = {{"value", m.min_sigma},
                    {"t", m.min_sigma_t},
                    {"position", v3(m.min_sigma_p)},
                    {"superellipsoid", m.min_sigma_superellipsoid},
                    {"between_samples", m.min_sigma_between}};
  j["entering"] = {
      {"samples", m.entering_samples},
      {"first_t", m.enter_t},
      {"sigma", m.enter_depth},
      {"superellipsoid", m.enter_superellipsoid},
      {"rule", "sigma < -sigma_tolerance (rounding resolution of sigma), at or between samples"}};
  j["safe"] = m.safe;
  if (r.has_joint_limits) {
    j["joint_margins"] = {
        {"position", {{"margin", r.position_margin}, {"joint", r.position_joint + 1}, {"t", r.position_t}}},
        {"velocity", {{"margin", r.velocity_margin}, {"joint", r.velocity_joint + 1}, {"t", r.velocity_t}}},
        {"torque", {{"margin", r.torque_margin}, {"joint", r.torque_joint + 1}, {"t", r.torque_t}}},
        {"clamped_steps", r.clamped_steps}};
  }
  j["qp"] = {{"solves", r.qp_solves},
             {"infeasible_steps", r.infeasible_steps},
             {"max_iteration_steps", r.qp_max_iterations},
             {"first_infeasible_t", r.first_infeasible_t},
             {"infeasible_reasons", r.infeasible_reasons}};
  json ev = json::array();
  for (const auto& e : r.events) {
    ev.push_back({{"superellipsoid", e.superellipsoid},
                  {"theta_deg", e.theta_deg},
                  {"guided", e.guided},
                  {"axis", e.axis},
                  {"sign", e.sign},
                  {"L", json::array({e.L[0], e.L[1], e.L[2]})},
                  {"rim_distance", json::array({e.rim_plus, e.rim_minus})},
                  {"eta_a", e.eta_a},
                  {"direction_a", v3(e.direction_a)},
                  {"direction_b", v3(e.direction_b)},
                  {"p1", v3(e.p1)},
                  {"p2", v3(e.p2)},
                  {"fa_start", e.t1},
                  {"fa_end", e.t2},
                  {"fb_start", e.t2},
                  {"fb_end", e.tb_end}});
  }
  j["guidance_events"] = ev;
  return j;
}

namespace {
double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}
}  // namespace

nlohmann::json timing_json(const FilterResult& r, double rate) {
  double total = 0.0;
  for (double s : r.step_seconds) total += s;
  const double simulated = r.samples.size() > 1 ? static_cast<double>(r.samples.size() - 1) / rate : 0.0;
  nlohmann::json j;
  j["format"] = "fghocbf.filter-timing";
  j["qp_solves"] = r.qp_seconds.size();
  j["qp_median_us"] = 1e6 * quantile(r.qp_seconds, 0.5);
  j["qp_p99_us"] = 1e6 * quantile(r.qp_seconds, 0.99);
  j["qp_max_us"] =
      r.qp_seconds.empty() ? 0.0 : 1e6 * *std::max_element(r.qp_seconds.begin(), r.qp_seconds.end());
  j["steps"] = r.step_seconds.size();
  j["step_median_us"] = 1e6 * quantile(r.step_seconds, 0.5);
  j["step_max_us"] =
      r.step_seconds.empty() ? 0.0 : 1e6 * *std::max_element(r.step_seconds.begin(), r.step_seconds.end());
  j["step_fraction_of_1ms"] = 1e3 * quantile(r.step_seconds, 0.5);
  j["total_s"] = total;
  j["realtime_factor"] = total > 0.0 ? simulated / total : 0.0;
  return j;
}

}  // namespace fg

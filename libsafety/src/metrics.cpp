#include "safety/metrics.hpp"

#include <cstdio>

#include "geometry/detour.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include "formats/io.hpp"
#include "safety/joint_trajectory.hpp"

namespace fg {

namespace {

void raise(Metrics::LimitRatio& l, double ratio, int joint, double t) {
  if (ratio > l.ratio || l.joint < 0) l = {ratio, joint, t};
}

// Metrics::within_limits' ratios from the written q, dq, tau columns.
void limit_ratios(const FilterResult& r, Metrics& m) {
  const std::size_t n = r.samples.size();
  if (n < 2 || r.samples.front().q.size() != 7 || r.q_min.size() != 7) return;
  const double dt = r.samples[1].t - r.samples[0].t;
  Eigen::Matrix<double, 7, 1> ddq_prev = Eigen::Matrix<double, 7, 1>::Zero();
  for (std::size_t k = 0; k < n; ++k) {
    const FilterSample& s = r.samples[k];
    for (int i = 0; i < 7; ++i) {
      const double mid = 0.5 * (r.q_max[i] + r.q_min[i]), half = 0.5 * (r.q_max[i] - r.q_min[i]);
      raise(m.q, std::abs(s.q[i] - mid) / half, i, s.t);
      raise(m.dq, std::abs(s.dq[i]) / r.dq_max[i], i, s.t);
      raise(m.tau, std::abs(s.tau[i]) / r.tau_max[i], i, s.t);
      if (k + 1 < n) {  // the last row's tau repeats the one before: no new command
        const double prev = k == 0 ? r.tau_before[i] : r.samples[k - 1].tau[i];
        raise(m.dtau, std::abs(s.tau[i] - prev) / dt / r.taudot_max[i], i, s.t);
      }
    }
    if (k + 1 == n) break;
    const FilterSample& nx = r.samples[k + 1];
    const double h = nx.t - s.t;
    for (int i = 0; i < 7; ++i) {
      raise(m.dq, std::abs(nx.q[i] - s.q[i]) / h / r.dq_max[i], i, s.t);
      const double ddq = (nx.dq[i] - s.dq[i]) / h;
      raise(m.ddq, std::abs(ddq) / r.ddq_max[i], i, s.t);
      raise(m.jerk, std::abs(ddq - ddq_prev[i]) / h / r.jerk_max[i], i, s.t);
      ddq_prev[i] = ddq;
    }
  }
}

Metrics::TargetOutcome target_outcome(const FilterResult& r, const TargetSpec& ts, double tol) {
  Metrics::TargetOutcome o;
  o.id = ts.id;
  o.position = ts.position;
  o.dwell = ts.t_last - ts.t_first;
  o.closest = std::numeric_limits<double>::infinity();
  const double dt = r.samples.size() > 1 ? r.samples[1].t - r.samples[0].t : 0.0;
  long in_window = 0, held = 0;
  std::size_t nearest_last = 0;
  for (std::size_t k = 0; k < r.samples.size(); ++k) {
    const FilterSample& s = r.samples[k];
    const double d = (s.p - ts.position).norm();
    if (d < o.closest) {
      o.closest = d;
      o.closest_t = s.t;
    }
    if (d <= tol && o.first_within_t < 0.0) o.first_within_t = s.t;
    if (std::abs(s.t - ts.t_last) < std::abs(r.samples[nearest_last].t - ts.t_last)) nearest_last = k;
    if (s.t >= ts.t_first - 1e-12 && s.t <= ts.t_last + 1e-12) {
      ++in_window;
      if (d <= tol) ++held;
    }
  }
  if (in_window == 0) {
    in_window = 1;
    held = (r.samples[nearest_last].p - ts.position).norm() <= tol ? 1 : 0;
  }
  o.reached = held == in_window;
  o.dwell_held = static_cast<double>(held - (held > 0 ? 1 : 0)) * dt;
  if (ts.cut_off) o.reached = false;
  if (!o.reached) {
    if (ts.cut_off)
      o.reason = "the run stopped before it";
    else if (ts.inside_grown)
      o.reason = "inside the grown envelope";
    else if (r.samples[nearest_last].v.norm() < 0.005)
      o.reason = "blocked on the way";
    else
      o.reason = "time ran out";
  }
  return o;
}

}  // namespace

Metrics compute_metrics(const FilterResult& r, double goal_tolerance) {
  Metrics m;
  if (r.samples.empty()) return m;
  double se2 = 0.0;
  m.min_sigma = r.samples.front().h_min;
  m.min_sigma_between = r.samples.front().h_min_between;
  m.min_sigma_p = r.samples.front().p;
  m.tip_clearance = r.samples.front().tip_clearance;
  Eigen::Vector3d side = Eigen::Vector3d::Zero();  // direction last counted (smoothness)
  for (std::size_t k = 0; k < r.samples.size(); ++k) {
    const FilterSample& s = r.samples[k];
    const double e = tracking_error(s.p, s.p_ref);
    {
      Eigen::Vector3d el = s.p - s.p_ref;
      const double vn = s.v_ref.norm();
      if (vn > 1e-9) el -= el.dot(s.v_ref / vn) * (s.v_ref / vn);
      const double l = el.norm();
      if (l > m.peak_lateral) {
        m.peak_lateral = l;
        m.peak_lateral_t = s.t;
      }
      if (l >= Metrics::reversal_threshold) {
        const Eigen::Vector3d u = el / l;
        if (side.squaredNorm() == 0.0) {
          side = u;
        } else if (u.dot(side) < 0.0) {
          ++m.lateral_reversals;
          side = u;
        }
      }
    }
    se2 += e * e;
    if (s.h_min < m.min_sigma) {
      m.min_sigma = s.h_min;
      m.min_sigma_t = s.t;
      m.min_sigma_p = s.p;
      m.min_sigma_superellipsoid = s.h_argmin;
    }
    m.min_sigma_between = std::min(m.min_sigma_between, s.h_min_between);
    m.tip_clearance = std::min(m.tip_clearance, s.tip_clearance);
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
  {  // the detour (geometry/detour.hpp)
    std::vector<Eigen::Vector3d> p(r.samples.size()), ref(r.samples.size());
    for (std::size_t k = 0; k < r.samples.size(); ++k) {
      p[k] = r.samples[k].p;
      ref[k] = r.samples[k].p_ref;
    }
    const Detour d = detour(p, ref);
    m.detour_length = d.length;
    if (d.length > 0.0) m.detour_t = r.samples[d.index].t;
  }
  m.max_error = m.detour_length;
  m.rms_error = std::sqrt(se2 / static_cast<double>(r.samples.size()));
  m.extra_path_length = m.path_length - m.reference_length;
  for (long c : r.body_inside_samples) m.body_inside_samples += c;
  m.collision_free = m.entering_samples == 0 && m.body_inside_samples == 0 && r.late_rows == 0;
  limit_ratios(r, m);
  m.within_limits = m.q.ratio <= 1.0 && m.dq.ratio <= 1.0 && m.ddq.ratio <= 1.0 && m.jerk.ratio <= 1.0 &&
                    m.tau.ratio <= 1.0 && m.dtau.ratio <= 1.0;
  m.goal_distance = (r.samples.back().p - r.goal).norm();
  m.task_done = true;
  for (const TargetSpec& ts : r.targets) {
    m.targets.push_back(target_outcome(r, ts, goal_tolerance));
    m.task_done = m.task_done && m.targets.back().reached;
  }
  m.safe = m.collision_free && m.within_limits;
  return m;
}

namespace {

nlohmann::json v3(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

// Per guarded body: its inside counts and clearances (the tip's from the metrics).
void bodies_json(const Metrics& m, const FilterResult& r, nlohmann::json& j) {
  using nlohmann::json;
  json bodies = json::object();
  auto finite = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
  bodies["tip"] = {{"inside_samples", m.entering_samples},
                   {"min_sigma", m.min_sigma_between},
                   {"clearance", finite(m.tip_clearance)}};
  for (std::size_t c = 0; c < r.body_names.size() && c < r.body_min.size(); ++c) {
    const double mn = r.body_min[c];
    bodies[r.body_names[c]] = {
        {"inside_samples", r.body_inside_samples[c]},
        {"first_inside_t", r.body_first_inside_t[c]},
        {"min_sigma", finite(mn)},
        {"clearance", c < r.body_clearance.size() ? finite(r.body_clearance[c]) : json(nullptr)}};
    if (c < r.body_clearance_between.size()) {  // the period between samples too (BodyVerifier)
      bodies[r.body_names[c]]["clearance_between"] = finite(r.body_clearance_between[c]);
      bodies[r.body_names[c]]["inside_between"] = r.body_inside_between[c];
      bodies[r.body_names[c]]["first_inside_superellipsoid"] = r.body_first_inside_superellipsoid[c];
    }
    if (c < r.body_clearance_exact.size()) {
      bodies[r.body_names[c]]["clearance_exact"] = finite(r.body_clearance_exact[c]);
      bodies[r.body_names[c]]["clearance_exact_t"] = r.body_clearance_exact_t[c];
    }
  }
  j["bodies"] = bodies;
}

// The limit ratios from the written columns, and libfranka's rate limiter at 1 kHz.
void limits_json(const Metrics& m, const FilterResult& r, nlohmann::json& j) {
  using nlohmann::json;
  auto lim = [](const Metrics::LimitRatio& l) { return json{{"ratio", l.ratio}, {"joint", l.joint + 1}, {"t", l.t}}; };
  j["limits"] = {{"q", lim(m.q)},     {"dq", lim(m.dq)},   {"ddq", lim(m.ddq)},
                 {"jerk", lim(m.jerk)}, {"tau", lim(m.tau)}, {"dtau", lim(m.dtau)},
                 {"rule", "finite differences of the written q, dq, tau at the control period; ratio <= 1 is within "
                          "panda.md's limit; at rest holding g(q0) before t0"}};
  if (r.samples.size() > 1 && r.samples.front().q.size() == 7 &&
      std::abs(r.samples[1].t - r.samples[0].t - 1e-3) < 1e-9) {
    const JointTrajectoryRatios jt = joint_trajectory_ratios(r);
    j["libfranka_rate_limiter"] = {
        {"q", jt.q}, {"dq", jt.dq}, {"ddq", jt.ddq}, {"jerk", jt.jerk},
        {"passes", jt.q <= 1.0 && jt.dq <= 1.0 && jt.ddq <= 1.0 && jt.jerk <= 1.0},
        {"rule", "differences of the written q at 1 ms against libfranka 0.8.0 rate_limiting.h's joint limits "
                 "(the --joint-trajectory file replayed by a JointPositions generator)"}};
  }
}

void task_json(const Metrics& m, const FilterResult& r, const FilterOptions& opt, nlohmann::json& j) {
  using nlohmann::json;
  j["task"] = {{"goal", v3(r.goal)},
               {"goal_tolerance", opt.goal_tolerance},
               {"final_distance", m.goal_distance},
               {"max_tracking_error", m.max_error}};
  json targets = json::array();
  for (const Metrics::TargetOutcome& t : m.targets)
    targets.push_back({{"id", t.id},
                       {"position", v3(t.position)},
                       {"reached", t.reached},
                       {"closest_distance", t.closest},
                       {"closest_t", t.closest_t},
                       {"first_within_t", t.first_within_t},
                       {"dwell", t.dwell},
                       {"dwell_held", t.dwell_held},
                       {"reason", t.reason}});
  j["task"]["targets"] = targets;
}

// Every option that changes the result, by the library's names.
void options_json(const FilterResult& r, const FilterOptions& opt, nlohmann::json& j) {
  const JointLimitOptions& jl = opt.joint_limits;
  j["options"] = {
      {"clearance", r.clearance},
      {"force_limit", opt.force_limit},
      {"speed_limit", opt.speed_limit},
      {"speed_gain", opt.speed_gain},
      {"margin_gain", opt.margin_gain},
      {"margin_floor", opt.margin_floor},
      {"slack_penalty", opt.slack_penalty},
      {"max_speed", opt.max_speed},
      {"check_substeps", opt.check_substeps},
      {"stiffness", opt.nominal.stiffness},
      {"damping", opt.nominal.damping},
      {"guidance", {{"beta", opt.guidance.beta}, {"eta_a", opt.guidance.eta_a}, {"eta_b", opt.guidance.eta_b},
                    {"tau", opt.guidance.tau}, {"hold_pd", opt.guidance.hold_pd},
                    {"rim_stiffness", opt.guidance.rim_stiffness}, {"rim_margin", opt.guidance.rim_margin},
                    {"sign", static_cast<int>(opt.guidance.sign)}, {"end", static_cast<int>(opt.guidance.end)}}},
      {"apf", {{"gain", opt.apf.gain}, {"range", opt.apf.rho0}}},
      {"whole_body", {{"enabled", opt.whole_body.enabled}, {"tool_length", opt.whole_body.tool_length},
                      {"tool_radius", opt.whole_body.tool_radius}, {"cull_distance", opt.whole_body.cull_distance},
                      {"clearance", opt.whole_body.clearance},
                      {"form", opt.whole_body.form == BarrierForm::sigma ? "sigma" : "radial"},
                      {"sliding_correction", opt.whole_body.sliding_correction}}},
      {"joint_limits", {{"enabled", jl.enabled}, {"position_margin", jl.position_margin},
                        {"position_alpha1", jl.position_alpha1}, {"position_alpha2", jl.position_alpha2},
                        {"velocity_gain", jl.velocity_gain}, {"velocity_fraction", jl.velocity_fraction},
                        {"torque_fraction", jl.torque_fraction}, {"dtau_fraction", jl.dtau_fraction},
                        {"ddq_fraction", jl.ddq_fraction}, {"jerk_fraction", jl.jerk_fraction}}},
      {"guide_slew", opt.guide_slew},
      {"guidance_mode", to_string(opt.guidance_mode)},
      {"tracking", to_string(opt.tracking)},
      {"plan", {{"grid_step", opt.plan.grid_step}, {"margin", opt.plan.margin}, {"lead", opt.plan.lead},
                {"tail", opt.plan.tail}, {"lateral_accel", opt.plan.lateral_accel},
                {"min_transition", opt.plan.min_transition}, {"max_offset", opt.plan.max_offset},
                {"directions", opt.plan.directions}}},
      {"gain_ramp_time", r.gain_ramp_time},
      {"goal_tolerance", opt.goal_tolerance}};
}

// Every option that changes the result, the per-body and per-limit figures, the task.
void verdict_json(const Metrics& m, const FilterResult& r, const FilterOptions& opt, nlohmann::json& j) {
  bodies_json(m, r, j);
  j["body_names"] = r.body_names;  // index = the CSV's body column
  j["late_rows"] = {{"count", r.late_rows}, {"first", r.first_late}};
  limits_json(m, r, j);
  task_json(m, r, opt, j);
  options_json(r, opt, j);
}

void qp_json(const FilterResult& r, nlohmann::json& j) {
  using nlohmann::json;
  j["qp"] = {{"solves", r.qp_solves},
             {"infeasible_steps", r.infeasible_steps},
             {"max_iteration_steps", r.qp_max_iterations},
             {"first_infeasible_t", r.first_infeasible_t},
             {"infeasible_reasons", r.infeasible_reasons}};
  json relaxed = json::array();
  for (const RowRelaxation& x : r.relaxations)
    relaxed.push_back({{"t", x.t}, {"row", x.row}, {"amount", x.amount}, {"tier", x.tier}});
  j["qp"]["relaxations"] = relaxed;
  j["qp"]["relaxed_rows"] = r.relaxed_rows;
  j["qp"]["relaxed_max"] = {{"tier1", r.relaxed_max[1]}, {"tier2", r.relaxed_max[2]}, {"tier3", r.relaxed_max[3]}};
}

void retime_json(const FilterResult& r, const FilterOptions& opt, nlohmann::json& j) {
  using nlohmann::json;
  json iv = json::array();
  for (const RetimeInterval& x : r.retime.intervals)
    iv.push_back({{"begin", x.begin}, {"end", x.end}, {"min_rate", x.min_rate}});
  const RetimeOptions& ro = opt.retime;
  j["retime"] = {{"enabled", r.retime.enabled},
                 {"runs", r.retime.runs},
                 {"delay", r.retime.delay},
                 {"intervals", iv},
                 {"stop", r.retime.stopped ? json{{"t", r.retime.stop_t},
                                                  {"reference_t", r.retime.stop_reference_t},
                                                  {"reason", r.retime.stop_reason}}
                                           : json(nullptr)},
                 {"options", {{"max_runs", ro.max_runs}, {"factor", ro.factor}, {"min_rate", ro.min_rate},
                              {"lead", ro.lead}, {"tail", ro.tail}, {"rate_slope", ro.rate_slope},
                              {"settle", ro.settle}}}};
}

nlohmann::json events_json(const FilterResult& r) {
  nlohmann::json ev = nlohmann::json::array();
  for (const auto& e : r.events) {
    ev.push_back({{"superellipsoid", e.superellipsoid},
                  {"theta_deg", e.theta_deg},
                  {"guided", e.guided},
                  {"axis", e.axis},
                  {"sign", e.sign},
                  {"L", nlohmann::json::array({e.L[0], e.L[1], e.L[2]})},
                  {"rim_distance", nlohmann::json::array({e.rim_plus, e.rim_minus})},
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
  return ev;
}

void plan_json(const FilterResult& r, const FilterOptions& opt, nlohmann::json& j) {
  using nlohmann::json;
  j["guidance"] = to_string(opt.guidance_mode);
  json dt = json::array();
  for (const auto& d : r.detours)
    dt.push_back({{"conflict", json::array({d.conflict_begin, d.conflict_end})},
                  {"hold", json::array({d.hold_begin, d.hold_end})},
                  {"rise", d.rise},
                  {"fall", d.fall},
                  {"open", d.open},
                  {"offset", v3(d.offset)},
                  {"shift", d.shift},
                  {"opposite_shift", d.opposite_shift},
                  {"superellipsoid", d.superellipsoid},
                  {"merged_conflicts", d.merged}});
  for (std::size_t k = 0; k < r.detours.size(); ++k)  // only when a target cut it (guidance_plan.hpp 5)
    if (r.detours[k].target_cut != 0) {
      dt[k]["target_cut"] = r.detours[k].target_cut;
      dt[k]["cut"] = r.detours[k].cut;
    }
  if (opt.guidance_mode == GuidanceMode::plan) {
    j["planned_detours"] = dt;
    j["plan_residual_conflicts"] = r.plan_residual;
    if (!r.plan_notes.empty()) j["plan_notes"] = r.plan_notes;
  }
}

void path_json(const Metrics& m, nlohmann::json& j) {
  j["detour_length"] = m.detour_length;
  j["detour_t"] = m.detour_t;
  j["max_error"] = m.max_error;
  j["rms_error"] = m.rms_error;
  j["path_length"] = m.path_length;
  j["reference_length"] = m.reference_length;
  j["extra_path_length"] = m.extra_path_length;
  j["smoothness"] = {{"extra_path_length", m.extra_path_length},
                     {"peak_lateral_deviation", m.peak_lateral},
                     {"peak_lateral_t", m.peak_lateral_t},
                     {"lateral_reversals", m.lateral_reversals},
                     {"rule", "lateral deviation = the part of p - p_ref across the reference velocity; a reversal = "
                              "its direction turning by more than 90 degrees (samples with >= 5 mm of it)"}};
}

void sigma_json(const Metrics& m, nlohmann::json& j) {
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
}

}  // namespace

nlohmann::json metrics_json(const Metrics& m, const FilterResult& r, const FilterOptions& opt) {
  nlohmann::json j;
  j["format"] = "fghocbf.filter-report";
  j["version"] = 1;
  j["method"] = to_string(opt.method);
  j["robot"] = r.robot;
  j["rate"] = opt.rate;
  j["barrier"] = opt.barrier.form == BarrierForm::sigma ? "sigma" : "radial";
  j["alpha1"] = opt.barrier.alpha1;
  j["alpha2"] = opt.barrier.alpha2;
  j["clearance"] = r.clearance;
  j["samples"] = r.samples.size();
  path_json(m, j);
  sigma_json(m, j);
  j["safe"] = m.safe;
  j["collision_free"] = m.collision_free;
  j["within_limits"] = m.within_limits;
  j["task_done"] = m.task_done;
  j["feasible"] = r.infeasible_steps == 0;
  verdict_json(m, r, opt, j);
  if (r.has_joint_limits) {
    j["joint_margins"] = {
        {"position", {{"margin", r.position_margin}, {"joint", r.position_joint + 1}, {"t", r.position_t}}},
        {"velocity", {{"margin", r.velocity_margin}, {"joint", r.velocity_joint + 1}, {"t", r.velocity_t}}},
        {"torque", {{"margin", r.torque_margin}, {"joint", r.torque_joint + 1}, {"t", r.torque_t}}},
        {"clamped_steps", r.clamped_steps}};
  }
  qp_json(r, j);
  retime_json(r, opt, j);
  j["guidance_events"] = events_json(r);
  if (opt.method == FilterMethod::fg_hocbf) plan_json(r, opt, j);
  return j;
}

namespace {
// Human messages: 4 significant digits; times to 0.1 ms (between-sample checks are finer than
// the 1 ms control period), in s.
std::string sig4(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}
std::string secs(double t) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.4f s", t);
  return buf;
}
}  // namespace

std::string verdict_message(const Metrics& m, const FilterResult& r, bool with_task) {
  std::ostringstream why;
  const char* sep = "";
  if (m.entering_samples > 0) {
    why << sep << "enters superellipsoids[" << m.enter_superellipsoid << "] at t = " << secs(m.enter_t)
        << " (sigma " << sig4(m.enter_depth) << ", beyond rounding; min sigma "
        << sig4(m.min_sigma_between) << ", " << m.entering_samples << " samples)";
    sep = "; ";
  }
  for (std::size_t c = 0; c < r.body_inside_samples.size(); ++c)
    if (r.body_inside_samples[c] > 0) {
      why << sep << r.body_names[c] << " inside the envelope grown by its radius at t = "
          << secs(r.body_first_inside_t[c]) << " (" << r.body_inside_samples[c] << " samples";
      if (c < r.body_inside_between.size() && r.body_inside_between[c] > 0)
        why << ", " << r.body_inside_between[c] << " of them only between samples";
      why << ")";
      sep = "; ";
    }
  if (r.late_rows > 0) {
    why << sep << r.late_rows << " whole-body rows started outside their safe set (" << r.first_late << ")";
    sep = "; ";
  }
  const std::pair<const char*, const Metrics::LimitRatio*> lims[] = {{"q", &m.q},     {"dq", &m.dq},   {"ddq", &m.ddq},
                                                                     {"jerk", &m.jerk}, {"tau", &m.tau}, {"dtau", &m.dtau}};
  for (const auto& [name, l] : lims)
    if (l->ratio > 1.0) {
      why << sep << "breaks the " << name << " limit: " << sig4(l->ratio) << " x the limit (joint "
          << l->joint + 1 << ", t = " << secs(l->t) << ")";
      sep = "; ";
    }
  const bool qp_failed = r.has_joint_limits && r.infeasible_steps > 0;  // the Franka's torque QP
  if (qp_failed) {
    why << sep << "the QP was infeasible at " << r.infeasible_steps << " steps, first at t = "
        << secs(r.first_infeasible_t) << " (" << (r.infeasible_reasons.empty() ? "" : r.infeasible_reasons[0])
        << ")";
    if (r.relaxed_rows > 0)
      why << ", " << r.relaxed_rows << " rows relaxed (largest " << sig4(*std::max_element(r.relaxed_max, r.relaxed_max + 4))
          << " N m)";
    sep = "; ";
  }
  if (r.retime.stopped) {
    why << sep << "stopped at t = " << secs(r.retime.stop_t) << " (reference time "
        << secs(r.retime.stop_reference_t) << ") because " << r.retime.stop_reason;
    sep = "; ";
  }
  if (!m.task_done && with_task) why << sep << task_message(m);
  if (why.str().empty()) return "";
  const bool unsafe = !m.collision_free || !m.within_limits || qp_failed;
  return std::string(unsafe ? "unsafe trajectory: " : "") + why.str() +
         (r.infeasible_steps > 0 && !qp_failed ? " (infeasible steps " + std::to_string(r.infeasible_steps) + ")" : "");
}

std::string clearance_summary(const Metrics& m, const FilterResult& r) {
  auto mm = [](double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4g mm", x * 1e3);
    return std::string(buf);
  };
  std::string out = "clearance tip " + mm(m.tip_clearance);
  int worst = -1;
  for (std::size_t c = 0; c < r.body_clearance.size() && c < r.body_names.size(); ++c)
    if (worst < 0 || r.body_clearance[c] < r.body_clearance[static_cast<std::size_t>(worst)]) worst = static_cast<int>(c);
  if (worst >= 0)
    out += ", bodies " + mm(r.body_clearance[static_cast<std::size_t>(worst)]) + " (" +
           r.body_names[static_cast<std::size_t>(worst)] + ")";
  return out;
}

std::string task_message(const Metrics& m) {
  if (m.task_done) return "";
  std::string out = "task not done:";
  const char* sep = " ";
  for (const Metrics::TargetOutcome& t : m.targets) {
    if (t.reached) continue;
    out += sep + ("target " + std::to_string(t.id) + " missed (" + t.reason + "; closest " +
                  sig4(t.closest * 1e3) + " mm at t = " + secs(t.closest_t) + ")");
    sep = ", ";
  }
  return out;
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
  // The controller's share of a step: the step less the simulated plant's integration.
  j["control_step_median_us"] = 1e6 * quantile(r.control_seconds, 0.5);
  j["control_step_p99_us"] = 1e6 * quantile(r.control_seconds, 0.99);
  j["total_s"] = total;
  j["realtime_factor"] = total > 0.0 ? simulated / total : 0.0;
  // The same on CPU time (the loop's thread): the step cost without the machine's other load.
  j["loop_cpu_s"] = r.loop_cpu_seconds;
  j["realtime_factor_cpu"] = r.loop_cpu_seconds > 0.0 ? simulated / r.loop_cpu_seconds : 0.0;
  // The samples' verification (FilterOptions::verify_thread: on a second thread) and the whole
  // run's wall time, loop and verification, start to finish.
  j["verify_cpu_s"] = r.verify_cpu_seconds;
  j["verify_wait_s"] = r.verify_wait_seconds;
  j["run_wall_s"] = r.run_wall_seconds;
  j["realtime_factor_run"] = r.run_wall_seconds > 0.0 ? simulated / r.run_wall_seconds : 0.0;
  return j;
}

}  // namespace fg

#include "safety/filter.hpp"

#include <algorithm>
#include <chrono>
#include <memory>
#include <cmath>
#include <limits>
#include <sstream>

#include "formats/io.hpp"
#include "filter_guidance.hpp"
#include "filter_input.hpp"
#include "safety/controller.hpp"
#include "sample_verifier.hpp"

namespace fg {

const char* to_string(FilterMethod m) {
  switch (m) {
    case FilterMethod::fg_hocbf:
      return "fg-hocbf";
    case FilterMethod::hocbf:
      return "hocbf";
    case FilterMethod::apf:
      return "apf";
  }
  return "?";
}

FilterMethod parse_filter_method(const std::string& s) {
  if (s == "fg-hocbf") return FilterMethod::fg_hocbf;
  if (s == "hocbf") return FilterMethod::hocbf;
  if (s == "apf") return FilterMethod::apf;
  throw std::invalid_argument("unknown method '" + s + "' (expected fg-hocbf, hocbf or apf)");
}

const char* to_string(GuidanceMode m) { return m == GuidanceMode::paper ? "paper" : "plan"; }
const char* to_string(Tracking m) { return m == Tracking::decoupled ? "decoupled" : "paper"; }

GuidanceMode parse_guidance_mode(const std::string& s) {
  if (s == "plan") return GuidanceMode::plan;
  if (s == "paper") return GuidanceMode::paper;
  throw std::invalid_argument("unknown guidance '" + s + "' (expected plan or paper)");
}

namespace {


void record_infeasible(double t, const std::string& reason, FilterSample& s, FilterResult& res) {
  s.infeasible = true;
  if (res.infeasible_steps == 0) res.first_infeasible_t = t;
  ++res.infeasible_steps;
  if (res.infeasible_reasons.size() < 10) res.infeasible_reasons.push_back("t = " + format_double(t) + ": " + reason);
}

// Touches every page of v's reserved storage, so that the loop's push_backs take no page fault:
// a 1 kHz loop must not, and on this machine first-touch faults were a large share of
// simulation 2's loop before this (perf record of fg-filter).
template <class T>
void prefault(std::vector<T>& v) {
  v.resize(v.capacity());
  v.clear();
}

// The loop's buffers for K periods, reserved and prefaulted: the samples (K + 1; the verifier
// relies on them never moving), step, control and QP times.
void reserve_loop_buffers(long K, bool use_qp, FilterResult& res) {
  res.samples.reserve(K + 1);
  res.step_seconds.reserve(K);
  res.control_seconds.reserve(K);
  if (use_qp) res.qp_seconds.reserve(K);
  prefault(res.samples);
  prefault(res.step_seconds);
  prefault(res.control_seconds);
  prefault(res.qp_seconds);
}

}  // namespace

std::string near_box_caution(const std::vector<SuperEllipsoid>& envelope, const FilterOptions& opt) {
  double n_max = 0.0;
  for (const auto& se : envelope) n_max = std::max(n_max, se.exponent);
  const bool sigma = opt.barrier.form == BarrierForm::sigma || opt.whole_body.form == BarrierForm::sigma;
  const bool paper = opt.method == FilterMethod::fg_hocbf && opt.guidance_mode == GuidanceMode::paper;
  if (!(n_max > 4.0) || !(sigma || paper)) return "";
  const char* what = paper && sigma ? "--guidance paper and a sigma barrier"
                                    : (paper ? "--guidance paper" : "a sigma barrier (eq. 15)");
  std::ostringstream os;
  os << what << " on super-ellipsoids of n up to " << n_max
     << ": on near-box shapes (n > 4) the torque QP may need relaxations or the tip stall (the default planned "
        "guidance and radial barrier have no such trouble; fg-fit --max-exponent 4 keeps n <= 4)";
  return os.str();
}

FilterResult run_filter(const std::vector<SuperEllipsoid>& envelope, const Reference& ref,
                        const std::string& name, Robot& robot, const FilterOptions& opt) {
  check_filter_options(envelope, opt);
  const double clearance = tip_clearance(robot, opt);
  std::vector<SuperEllipsoid> bset;
  for (const auto& se : envelope) bset.push_back(offset_superellipsoid(se, clearance));
  check_reference(envelope, bset, ref, name, opt, clearance);

  FilterResult res;
  res.robot = robot.name();
  res.clearance = clearance;
  res.goal = Eigen::Vector3d(ref.x.back(), ref.y.back(), ref.z.back());
  res.targets = reference_targets(ref, bset);
  const std::unique_ptr<Controller> controller = make_controller(robot, envelope, bset, ref, name, opt, clearance, res);
  Resampler rs(ref);
  const double dt = 1.0 / opt.rate, t0 = ref.t.front();
  const long K = period_count(ref, opt, name);
  const bool use_qp = opt.method != FilterMethod::apf;
  reserve_loop_buffers(K, use_qp, res);
  ForceGuidance guidance(envelope, opt.guidance);
  std::unique_ptr<FilterPlan> plan;
  PlanState plan_state;
  if (opt.method == FilterMethod::fg_hocbf && opt.guidance_mode == GuidanceMode::plan)
    plan = std::make_unique<FilterPlan>(make_plan(envelope, ref, controller->plan_bodies(opt), clearance, opt));
  Eigen::Vector3d guide_applied = Eigen::Vector3d::Zero();

  const double cpu0 = thread_cpu_seconds();
  const auto wall0 = std::chrono::steady_clock::now();
  // After the reserve: res.samples stays put.
  SampleVerifier verifier(envelope, controller->body_verifier(envelope, opt, clearance), opt, dt, res);
  for (long k = 0; k <= K; ++k) {
    const auto step0 = std::chrono::steady_clock::now();
    const double t = t0 + static_cast<double>(k) * dt;
    FilterSample s;
    s.t = t;
    rs.at(t, s.p_ref, s.v_ref);
    const TipState& tip = robot.tip();
    s.p = tip.position;
    s.v = tip.velocity;
    controller->begin_step(k, t, res);
    if (ref.has_axis) controller->set_tool_axis(rs.axis_at(t));
    s.q = robot.q();
    s.dq = robot.dq();
    s.tau = robot.tau();
    if (k == K) {
      if (k > 0) s.tau = res.samples.back().tau;  // repeats the last period's torque
      res.samples.push_back(std::move(s));
      break;
    }

    ControlInput in;
    in.t = t;
    in.position = s.p;
    in.acceleration = rs.acceleration_at(t);
    in.nominal_tracking = nominal_force(s.p_ref, s.v_ref, s.p, s.v, opt.nominal);  // eq. 20
    in.nominal = guided_nominal(s, in.nominal_tracking, guidance, plan.get(), plan_state, tip.B,
                                controller->slews_guidance(), dt, opt, guide_applied);
    s.nominal = in.nominal;
    const ControlCommand c = controller->command(in);
    if (c.solved_qp) {
      res.qp_seconds.push_back(c.qp_seconds);
      ++res.qp_solves;
      if (c.status == QpStatus::max_iterations) ++res.qp_max_iterations;
      if (c.infeasible) record_infeasible(t, c.reason, s, res);
    }
    s.force = c.force;
    s.tau = controller->recorded_torque(c);
    res.samples.push_back(std::move(s));
    verifier.written(static_cast<long>(res.samples.size()));
    const double plant = controller->apply(c, dt);
    res.step_seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - step0).count());
    res.control_seconds.push_back(res.step_seconds.back() - plant);
    if (opt.progress && (k % 1000 == 0)) opt.progress(static_cast<double>(k) / static_cast<double>(K));
  }
  verifier.finish(static_cast<long>(res.samples.size()));
  res.run_wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  res.loop_cpu_seconds = thread_cpu_seconds() - cpu0;
  res.events = guidance.events();
  if (plan) {
    res.detours = plan->plan.detours();
    for (PlannedDetour& d : res.detours)
      for (double* x : {&d.conflict_begin, &d.conflict_end, &d.hold_begin, &d.hold_end}) *x = plan->time.real(*x);
    res.plan_residual = plan->plan.residual_conflicts();
    res.plan_notes = plan_target_notes(res.detours);
  }
  controller->finish(res);
  if (opt.progress) opt.progress(1.0);
  return res;
}

}  // namespace fg

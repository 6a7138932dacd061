#include "filter_guidance.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "filter_input.hpp"
#include "formats/io.hpp"

namespace fg {

double MovingTime::operator()(double t, std::size_t& cursor) const {
  if (identity || grid.empty()) return t;
  if (!(t > grid.front())) return t - grid.front() + moving.front();
  while (cursor + 1 < grid.size() && grid[cursor + 1] <= t) ++cursor;
  if (cursor + 1 >= grid.size()) return t - grid.back() + moving.back();
  if (moving[cursor + 1] == moving[cursor]) return moving[cursor];  // a dwell
  return moving[cursor] + (t - grid[cursor]);
}

double MovingTime::real(double m) const {
  if (identity || grid.empty()) return m;
  if (!(m > moving.front())) return m - moving.front() + grid.front();
  const auto it = std::lower_bound(moving.begin(), moving.end(), m);
  if (it == moving.end()) return m - moving.back() + grid.back();
  const std::size_t j = static_cast<std::size_t>(it - moving.begin());  // moving[j] >= m > moving[j - 1]
  return grid[j] - (moving[j] - m);
}

Eigen::Vector3d guided_nominal(const FilterSample& s, const Eigen::Vector3d& Fno, ForceGuidance& guidance,
                               const FilterPlan* plan, PlanState& ps, const Eigen::Matrix3d& tip_mobility, bool slew,
                               double dt, const FilterOptions& opt, Eigen::Vector3d& guide_applied) {
  Eigen::Vector3d Fn = Fno;
  if (opt.method != FilterMethod::fg_hocbf) return Fn;
  Eigen::Vector3d G;
  if (plan) {  // guidance_plan.hpp 4: the PD of eq. 20 on the planned detour, on the plan's clock
    Eigen::Vector3d o, od, odd;
    double te = plan->plan.clock(plan->time(s.t, ps.moving_cursor), s.p, ps.cursor);
    for (const FilterPlan::TargetRows& r : plan->targets)  // a target's rows: at its pin, where o = 0
      if (s.t >= r.first - 1e-9 && s.t <= r.last + 1e-9) te = r.pin;
    plan->plan.offset(te, o, od, odd);
    const double rate = std::isfinite(ps.te) ? std::clamp((te - ps.te) / dt, 0.0, 2.0) : 1.0;  // dt_e / dt
    ps.te = te;
    G = opt.nominal.stiffness * o + opt.nominal.damping * rate * od;
    if (odd.squaredNorm() > 0.0) G += tip_mobility.ldlt().solve(odd * (rate * rate));  // Lambda odd, Lambda = B^-1
  } else {
    G = guidance.update(s.t, s.p_ref, s.v_ref, s.p);
  }
  if (slew && opt.guide_slew > 0.0) {
    const double step = opt.guide_slew * dt, d = (G - guide_applied).norm();
    guide_applied = d > step ? Eigen::Vector3d(guide_applied + (G - guide_applied) * (step / d)) : G;
  } else {
    guide_applied = G;
  }
  Fn += guide_applied;
  const Eigen::Vector3d& d = guidance.active_a();
  if (opt.guidance.hold_pd && d.squaredNorm() > 0.0) {
    const Eigen::Vector3d u = d.normalized();
    const double ke = opt.nominal.stiffness * (s.p_ref - s.p).dot(u);
    if (ke < 0.0) Fn -= ke * u;  // guidance.hpp hold_pd
  }
  return Fn;
}

FilterPlan make_plan(const std::vector<SuperEllipsoid>& envelope, const Reference& ref,
                       const std::vector<PlanBody>& tool_bodies, double clearance, const FilterOptions& opt) {
  Resampler rs(ref);
  std::vector<double> times;
  std::vector<Eigen::Vector3d> pos;
  const double t0 = ref.t.front(), t1 = ref.t.back(), h = opt.plan.grid_step;
  if (!(h > 0.0)) throw std::invalid_argument("guidance plan: the grid step must be > 0");
  const long n = static_cast<long>(std::ceil((t1 - t0) / h - 1e-9));
  FilterPlan out;
  long kept = 0;
  std::vector<Eigen::Matrix3d> rot;
  const Eigen::Vector3d axis0 = ref.has_axis ? rs.axis_at(t0) : Eigen::Vector3d::UnitZ();
  for (long i = 0; i <= n; ++i) {
    const double t = std::min(t1, t0 + static_cast<double>(i) * h);
    Eigen::Vector3d p, v;
    rs.at(t, p, v);
    out.time.grid.push_back(t0 + static_cast<double>(i) * h);
    // A grid step over which the reference moves less than 1 nm is part of a dwell.
    if (i > 0 && (p - pos.back()).norm() <= 1e-9) {
      out.time.moving.push_back(out.time.moving.back());
      out.time.identity = false;
      continue;
    }
    out.time.moving.push_back(t0 + static_cast<double>(kept) * h);
    times.push_back(t0 + static_cast<double>(kept) * h);
    pos.push_back(p);
    if (ref.has_axis) {  // the tool turned from its start orientation to this point's axis
      const Eigen::Vector3d a = rs.axis_at(t);
      rot.push_back(Eigen::Quaterniond::FromTwoVectors(axis0, a).toRotationMatrix());
    }
    ++kept;
  }
  if (times.size() < 2) {  // a reference that never moves: a plan with nothing to detour
    times.push_back(t0 + h);
    pos.push_back(pos.back());
    if (!rot.empty()) rot.push_back(rot.back());
  }
  // The targets' pins: the plan time of each target's first row (its dwell stands still there).
  std::vector<PlanPin> pins;
  {
    std::size_t cursor = 0;
    const std::size_t nr = ref.t.size();
    for (std::size_t i = 0; i < nr; ++i) {
      const int k = ref.target.empty() ? (i + 1 == nr ? 1 : 0) : ref.target[i];
      if (k == 0) continue;
      if (out.targets.empty() || out.targets.back().id != k || ref.target.empty() || ref.target[i - 1] != k) {
        FilterPlan::TargetRows r;
        r.id = k;
        r.first = ref.t[i];
        r.pin = out.time(ref.t[i], cursor);
        out.targets.push_back(r);
        pins.push_back({k, r.pin});
      }
      out.targets.back().last = ref.t[i];
    }
  }
  std::vector<PlanBody> bodies(1);
  bodies[0].radius = clearance;
  bodies.insert(bodies.end(), tool_bodies.begin(), tool_bodies.end());
  out.plan = GuidancePlan(envelope, times, pos, bodies, opt.plan, pins, rot);
  return out;
}

std::vector<std::string> plan_target_notes(const std::vector<PlannedDetour>& detours) {
  std::vector<std::string> out;
  for (std::size_t k = 0; k < detours.size(); ++k) {
    const PlannedDetour& d = detours[k];
    if (d.target_cut == 0) continue;
    out.push_back("planned detour " + std::to_string(k + 1) + " (conflict t = " + format_double(d.conflict_begin) +
                  " to " + format_double(d.conflict_end) + " s) " + d.cut + " at target " +
                  std::to_string(d.target_cut) + ": the guidance never moves a target" +
                  (d.open ? "" : "; no detour there, the barrier rows alone keep the clearance"));
  }
  return out;
}

}  // namespace fg

#include "filter_guidance.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "filter_input.hpp"

namespace fg {

Eigen::Vector3d guided_nominal(const FilterSample& s, const Eigen::Vector3d& Fno, ForceGuidance& guidance,
                               const GuidancePlan* plan, PlanState& ps, const Eigen::Matrix3d& tip_mobility, bool slew,
                               double dt, const FilterOptions& opt, Eigen::Vector3d& guide_applied) {
  Eigen::Vector3d Fn = Fno;
  if (opt.method != FilterMethod::fg_hocbf) return Fn;
  Eigen::Vector3d G;
  if (plan) {  // guidance_plan.hpp 4: the PD of eq. 20 on the planned detour, on the plan's clock
    Eigen::Vector3d o, od, odd;
    const double te = plan->clock(s.t, s.p, ps.cursor);
    plan->offset(te, o, od, odd);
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

GuidancePlan make_plan(const std::vector<SuperEllipsoid>& envelope, const Reference& ref,
                       const std::vector<PlanBody>& tool_bodies, double clearance, const FilterOptions& opt) {
  Resampler rs(ref);
  std::vector<double> times;
  std::vector<Eigen::Vector3d> pos;
  const double t0 = ref.t.front(), t1 = ref.t.back(), h = opt.plan.grid_step;
  if (!(h > 0.0)) throw std::invalid_argument("guidance plan: the grid step must be > 0");
  const long n = static_cast<long>(std::ceil((t1 - t0) / h - 1e-9));
  for (long i = 0; i <= n; ++i) {
    const double t = std::min(t1, t0 + static_cast<double>(i) * h);
    Eigen::Vector3d p, v;
    rs.at(t, p, v);
    times.push_back(t0 + static_cast<double>(i) * h);
    pos.push_back(p);
  }
  std::vector<PlanBody> bodies(1);
  bodies[0].radius = clearance;
  bodies.insert(bodies.end(), tool_bodies.begin(), tool_bodies.end());
  return GuidancePlan(envelope, times, pos, bodies, opt.plan);
}

}  // namespace fg

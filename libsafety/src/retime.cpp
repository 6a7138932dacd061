#include "safety/retime.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "filter_input.hpp"
#include "formats/io.hpp"
#include "safety/franka_robot.hpp"
#include "safety/metrics.hpp"

namespace fg {

namespace {

constexpr double kPi = 3.14159265358979323846;
// A stop's reference is at rest once its clock's rate is below 1e-3 or within two periods'
// deceleration of 0 (the discrete clock would creep there).
bool resting(double rho, double rate_slope, double dt) { return rho < 1e-3 || rho <= 2.0 * rate_slope * dt; }

void check_retime_options(const RetimeOptions& o) {
  if (o.max_runs < 1) throw std::invalid_argument("retime: max_runs must be >= 1");
  if (!(o.factor > 0.0 && o.factor < 1.0)) throw std::invalid_argument("retime: factor must be in (0, 1)");
  if (!(o.min_rate > 0.0 && o.min_rate < 1.0)) throw std::invalid_argument("retime: min_rate must be in (0, 1)");
  if (!(o.lead >= 0.0) || !(o.tail >= 0.0) || !(o.settle >= 0.0))
    throw std::invalid_argument("retime: lead, tail and settle must be >= 0");
  if (!(o.rate_slope > 0.0) || !std::isfinite(o.rate_slope))
    throw std::invalid_argument("retime: rate_slope must be > 0");
}

// The first thing of a run that asks for a re-timing: a relaxed QP step, or the worst ratio of a
// broken limit, whichever comes first (written time).
struct Event {
  bool any = false;
  double t = 0.0;
  std::string why;
};

Event first_event(const FilterResult& r, const FilterOptions& opt) {
  Event e;
  if (r.infeasible_steps > 0) {
    e.any = true;
    e.t = r.first_infeasible_t;
    e.why = "the torque QP needed a relaxation";
  }
  if (!r.has_joint_limits) return e;
  const Metrics m = compute_metrics(r, opt.goal_tolerance);
  const std::pair<const char*, const Metrics::LimitRatio*> lims[] = {
      {"q", &m.q}, {"dq", &m.dq}, {"ddq", &m.ddq}, {"jerk", &m.jerk}, {"tau", &m.tau}, {"dtau", &m.dtau}};
  for (const auto& [what, l] : lims)
    if (l->ratio > 1.0 && (!e.any || l->t < e.t)) {
      e.any = true;
      e.t = l->t;
      e.why = std::string("the ") + what + " limit breaks (" + format_double(l->ratio) + " x, joint " +
              std::to_string(l->joint + 1) + ")";
    }
  return e;
}

bool has_stop(const std::vector<RetimeWindow>& w) {
  return std::any_of(w.begin(), w.end(), [](const RetimeWindow& x) { return x.rate == 0.0; });
}

}  // namespace

double retime_rate(const std::vector<RetimeWindow>& windows, double s, double rate_slope) {
  double rho = 1.0;
  for (const RetimeWindow& w : windows) {
    if (w.rate == 0.0) {  // a stop: constant deceleration of the clock, at rest from w.begin on
      rho = std::min(rho, s >= w.begin ? 0.0 : std::sqrt(2.0 * rate_slope * (w.begin - s)));
      continue;
    }
    double v = w.rate;
    const double d = s < w.begin ? w.begin - s : (s > w.end ? s - w.end : 0.0);
    if (d > 0.0) {
      const double L = 0.5 * kPi * (1.0 - w.rate) / rate_slope;
      v = d >= L ? 1.0 : w.rate + (1.0 - w.rate) * 0.5 * (1.0 - std::cos(kPi * d / L));
    }
    rho = std::min(rho, v);
  }
  return rho;
}

Reference retimed_reference(const Reference& ref, const std::vector<RetimeWindow>& windows, double rate,
                            double rate_slope, double settle, std::vector<double>& s_out) {
  Resampler rs(ref);
  const double dt = 1.0 / rate, t0 = ref.t.front(), t_end = ref.t.back();
  const bool stop = has_stop(windows);
  Reference out;
  out.has_velocity = true;
  out.has_axis = ref.has_axis;
  // The targets' reference-time spans: a row at reference time s in [t_first, t_last] of target k
  // is a row of target k (its position is the target's there: the reference rests).
  struct Span {
    double a, b;
    int id;
  };
  std::vector<Span> spans;
  for (std::size_t i = 0; i < ref.target.size(); ++i) {
    if (ref.target[i] == 0) continue;
    if (i > 0 && ref.target[i - 1] == ref.target[i])
      spans.back().b = ref.t[i];
    else
      spans.push_back({ref.t[i], ref.t[i], ref.target[i]});
  }
  std::size_t span = 0;
  s_out.clear();
  double s = t0;
  long rest_k = -1;
  for (long k = 0; k <= kMaxFilterSamples; ++k) {
    double rho = retime_rate(windows, s, rate_slope);
    const bool at_rest = stop && resting(rho, rate_slope, dt);
    if (at_rest) {
      rho = 0.0;
      if (rest_k < 0) rest_k = k;
    }
    Eigen::Vector3d p, v;
    rs.at(s, p, v);
    out.t.push_back(t0 + static_cast<double>(k) * dt);
    out.x.push_back(p.x());
    out.y.push_back(p.y());
    out.z.push_back(p.z());
    out.vx.push_back(v.x() * rho);
    out.vy.push_back(v.y() * rho);
    out.vz.push_back(v.z() * rho);
    if (ref.has_axis) {
      const Eigen::Vector3d a = rs.axis_at(s);
      out.ax.push_back(a.x());
      out.ay.push_back(a.y());
      out.az.push_back(a.z());
    }
    if (!ref.target.empty()) {
      while (span < spans.size() && spans[span].b < s) ++span;
      out.target.push_back(span < spans.size() && s >= spans[span].a ? spans[span].id : 0);
    }
    s_out.push_back(s);
    if (s >= t_end && k > 0) break;
    if (at_rest) {
      if (k > 0 && static_cast<double>(k - rest_k) * dt >= settle) break;
      continue;
    }
    const double mid = s + 0.5 * dt * rho;
    s = s + dt * retime_rate(windows, mid, rate_slope);
    if (s > t_end - 1e-6 * dt) s = t_end;  // the sum of the periods' rounding
  }
  return out;
}

FilterResult run_filter_retimed(const std::vector<SuperEllipsoid>& envelope, const Reference& ref,
                                const std::string& name, Robot& robot, const FilterOptions& opt) {
  const RetimeOptions& ro = opt.retime;
  if (!ro.enabled || dynamic_cast<FrankaRobot*>(&robot) == nullptr) return run_filter(envelope, ref, name, robot, opt);
  check_retime_options(ro);
  FilterResult res = run_filter(envelope, ref, name, robot, opt);
  std::vector<RetimeWindow> windows;
  Reference cur;            // the re-timed reference of the last run (empty: the one given)
  std::vector<double> s_of;  // its reference time per row
  int runs = 1;
  std::string stop_reason;
  const double t0 = ref.t.front(), dt = 1.0 / opt.rate;
  while (runs < ro.max_runs) {
    const Event e = first_event(res, opt);
    if (!e.any) break;
    const std::size_t k = static_cast<std::size_t>(std::llround(std::max(0.0, e.t - t0) / dt));
    const double s_e = s_of.empty() ? e.t : s_of[std::min(k, s_of.size() - 1)];
    const double f = ro.factor * retime_rate(windows, s_e, ro.rate_slope);
    std::vector<RetimeWindow> next = windows;
    bool stopping = has_stop(windows) || f < ro.min_rate || runs + 1 >= ro.max_runs;  // the last run stops
    if (!stopping) {
      next.push_back({s_e - ro.lead, s_e + ro.tail, f});
      std::vector<double> s_next;
      Reference r = retimed_reference(ref, next, opt.rate, ro.rate_slope, ro.settle, s_next);
      if (s_next.back() < ref.t.back()) {
        stopping = true;  // the slowed reference would not fit in one run
      } else {
        cur = std::move(r);
        s_of = std::move(s_next);
      }
    }
    if (stopping) {  // brake the reference to rest before the event (earlier than any stop so far)
      next = windows;
      next.erase(std::remove_if(next.begin(), next.end(), [](const RetimeWindow& w) { return w.rate == 0.0; }),
                 next.end());
      double s_stop = s_e - ro.lead;
      for (const RetimeWindow& w : windows)
        if (w.rate == 0.0) s_stop = std::min(s_stop, w.begin - ro.lead);
      next.push_back({std::max(t0, s_stop), std::numeric_limits<double>::infinity(), 0.0});
      stop_reason = e.why + " at reference time " + format_double(s_e) + " s (run " + std::to_string(runs) +
                    ", clock rate " + format_double(retime_rate(windows, s_e, ro.rate_slope)) + " there)";
      cur = retimed_reference(ref, next, opt.rate, ro.rate_slope, ro.settle, s_of);
    }
    windows = std::move(next);
    res = run_filter(envelope, cur, name, robot, opt);
    ++runs;
  }
  // Targets the re-timed reference never got to (a stop before them): missed, cut off.
  {
    for (const TargetSpec& t : reference_targets(ref, {})) {
      bool seen = false;
      for (const TargetSpec& u : res.targets) seen = seen || u.id == t.id;
      if (seen) continue;
      TargetSpec c = t;
      c.cut_off = true;
      res.targets.push_back(c);
    }
  }
  RetimeSummary& sum = res.retime;
  sum.enabled = true;
  sum.runs = runs;
  if (s_of.empty()) return res;
  const std::size_t n = s_of.size();
  sum.delay = (cur.t.back() - t0) - (s_of.back() - t0);
  const bool stop = has_stop(windows);
  for (std::size_t k = 0; k < n; ++k) {
    double rho = retime_rate(windows, s_of[k], ro.rate_slope);
    if (stop && resting(rho, ro.rate_slope, dt)) {
      rho = 0.0;
      if (!sum.stopped) {
        sum.stopped = true;
        sum.stop_t = cur.t[k];
        sum.stop_reference_t = s_of[k];
        sum.stop_reason = stop_reason;
      }
    }
    if (rho < 1.0) {
      if (sum.intervals.empty() || sum.intervals.back().end < cur.t[k] - 1.5 * dt)
        sum.intervals.push_back({cur.t[k], cur.t[k], rho});
      sum.intervals.back().end = cur.t[k];
      sum.intervals.back().min_rate = std::min(sum.intervals.back().min_rate, rho);
    }
  }
  return res;
}

}  // namespace fg

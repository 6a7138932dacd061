#include "safety/guidance_plan.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <thread>

#include "safety/barrier.hpp"
#include "safety/segment_sigma.hpp"

namespace fg {

double smoothstep5(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
}

double smoothstep5_rate(double u) {
  if (u <= 0.0 || u >= 1.0) return 0.0;
  return 30.0 * u * u * (1.0 - u) * (1.0 - u);
}

double smoothstep5_accel(double u) {
  if (u <= 0.0 || u >= 1.0) return 0.0;
  return 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u);
}

namespace {

constexpr double kQuinticPeakAccel = 10.0 / std::numbers::sqrt3;  // max |S''| on [0, 1]

double transition_time(double shift, const GuidancePlanOptions& o) {
  return std::max(o.min_transition, std::sqrt(kQuinticPeakAccel * shift / o.lateral_accel));
}

void check_options(const GuidancePlanOptions& o) {
  const bool ok = o.grid_step > 0.0 && o.margin >= 0.0 && o.lead >= 0.0 && o.tail >= 0.0 && o.lateral_accel > 0.0 &&
                  o.min_transition > 0.0 && o.max_offset > 0.0 && o.offset_step > 0.0 && o.offset_tolerance > 0.0 &&
                  o.directions >= 2 && o.directions <= 4096 && o.max_replans >= 0 && std::isfinite(o.max_offset) &&
                  std::isfinite(o.lateral_accel);
  if (!ok) throw std::invalid_argument("guidance plan: options out of range");
}

}  // namespace

GuidancePlan::GuidancePlan(const std::vector<SuperEllipsoid>& envelope, const std::vector<double>& times,
                           const std::vector<Eigen::Vector3d>& positions, const std::vector<PlanBody>& bodies,
                           const GuidancePlanOptions& opt, const std::vector<PlanPin>& pins,
                           const std::vector<Eigen::Matrix3d>& rotations)
    : opt_(opt), t_(times), p_(positions), bodies_(bodies), pins_(pins), rotations_(rotations) {
  check_options(opt);
  if (!rotations_.empty() && rotations_.size() != t_.size())
    throw std::invalid_argument("guidance plan: one rotation per grid point, or none");
  if (t_.size() < 2 || t_.size() != p_.size() || bodies_.empty())
    throw std::invalid_argument("guidance plan: needs a reference of two or more grid points and a body");
  for (std::size_t j = 0; j < envelope.size(); ++j)
    for (std::size_t b = 0; b < bodies_.size(); ++b) {
      Set s;
      s.se = offset_superellipsoid(envelope[j], bodies_[b].radius + opt_.margin);
      s.body = static_cast<int>(b);
      s.source = static_cast<int>(j);
      // A point q is outside the set when |q - c| exceeds the set's bounding radius: the set lies
      // in its box of semi-axes s (|q_i| <= s_i), so within |s| of the centre.
      s.reach = s.se.semi_axes.norm();
      s.outside_d2 = scaled_segment_outside_threshold(s.se.exponent);
      sets_.push_back(s);
    }

  std::vector<PlannedDetour> raw = find_conflicts();  // 1
  join_and_grow(raw);                                 // 2-3
  apply_pins();                                       // 5
  find_rests();                                       // 6
  split_at_rests();
  for (std::size_t i = 0; i < p_.size(); ++i)
    if (pose_conflicts(i, planned_[i])) ++residual_;
}

// 1. The conflicts of the reference itself, each planned alone.
std::vector<PlannedDetour> GuidancePlan::find_conflicts() const {
  std::vector<PlannedDetour> raw;
  for (std::size_t i = 0; i < p_.size();) {
    int which = -1;
    if (!pose_conflicts(i, p_[i], &which)) {
      ++i;
      continue;
    }
    std::size_t k = i;
    while (k + 1 < p_.size() && pose_conflicts(k + 1, p_[k + 1])) ++k;
    PlannedDetour d;
    d.conflict_begin = t_[i];
    d.conflict_end = t_[k];
    d.hold_begin = t_[i] - opt_.lead;
    d.hold_end = t_[k] + opt_.tail;
    d.superellipsoid = which;
    raw.push_back(d);
    i = k + 1;
  }
  for (PlannedDetour& d : raw) plan_detour(d);

  return raw;
}

// 2-3. Join or merge neighbouring detours, grow windows whose transitions conflict, replan;
// leaves the result in detours_ and its profile built.
void GuidancePlan::join_and_grow(std::vector<PlannedDetour>& raw) {
  for (int round = 0;; ++round) {
    bool changed = false;
    std::vector<PlannedDetour> next;
    for (PlannedDetour& d : raw) d.joined_next = false;
    for (PlannedDetour& d : raw) {
      if (next.empty()) {
        next.push_back(d);
        continue;
      }
      PlannedDetour& m = next.back();
      m.joined_next = false;
      const double gap = d.hold_begin - m.hold_end;
      if (gap >= m.fall + d.rise) {  // back to 0 in between
        next.push_back(d);
        continue;
      }
      const double direct = transition_time((d.offset - m.offset).norm(), opt_);
      if (m.open && d.open && gap >= direct) {  // one transition from m's shift to d's
        m.joined_next = true;
        next.push_back(d);
        continue;
      }
      m.hold_end = std::max(m.hold_end, d.hold_end);  // too close: one detour over both
      m.conflict_end = std::max(m.conflict_end, d.conflict_end);
      m.merged += d.merged;
      plan_detour(m);
      changed = true;
    }
    raw.swap(next);
    detours_ = raw;
    build_profile();
    if (round >= opt_.max_replans) break;
    for (std::size_t k = 0; k < raw.size(); ++k) {
      PlannedDetour& d = raw[k];
      if (!d.open) continue;
      // The transition into d (a rise, or the joined transition from the previous detour) and
      // the one out of it (a fall; a joined one is checked as the next detour's way in).
      const bool joined_in = k > 0 && raw[k - 1].joined_next;
      const double in0 = joined_in ? raw[k - 1].hold_end : d.hold_begin - d.rise;
      bool in_bad = false, out_bad = false;
      for (std::size_t i = index(in0); i < p_.size() && t_[i] < d.hold_begin; ++i)
        if (t_[i] > in0 && pose_conflicts(i, planned_[i])) in_bad = true;
      if (!d.joined_next)
        for (std::size_t i = index(d.hold_end); i < p_.size() && t_[i] < d.hold_end + d.fall; ++i)
          if (t_[i] > d.hold_end && pose_conflicts(i, planned_[i])) out_bad = true;
      if (in_bad && joined_in && !d.prefers_previous) {  // first: the side nearest the previous shift
        d.prefers_previous = true;
        plan_detour(d, &raw[k - 1].offset);
        changed = true;
        continue;
      }
      if (in_bad && joined_in) {  // a joined transition that still conflicts: merge the two
        PlannedDetour& m = raw[k - 1];
        m.hold_end = d.hold_end;
        m.conflict_end = d.conflict_end;
        m.merged += d.merged;
        m.joined_next = d.joined_next;
        plan_detour(m);
        raw.erase(raw.begin() + static_cast<long>(k));
        changed = true;
        break;  // indices moved: next round
      }
      if (in_bad) d.hold_begin -= std::max(d.rise, opt_.min_transition);
      if (out_bad) d.hold_end += std::max(d.fall, opt_.min_transition);
      if (in_bad || out_bad) {
        plan_detour(d);
        changed = true;
      }
    }
    if (!changed) break;
  }
}

// 5. Every pin gets a zero offset: the detours whose profile is non-zero there are cut.
namespace {

// Records on d that pin `id` cut it, and how.
void mark_cut(PlannedDetour& d, int id, const std::string& what) {
  if (d.target_cut == 0) d.target_cut = id;
  if (d.cut.find(what) == std::string::npos) d.cut += (d.cut.empty() ? "" : ", ") + what;
}

// d's profile is zero from m on (d not joined to the next detour; its hold may end after m);
// fl: the shortest transition.
void end_before(PlannedDetour& d, double m, int id, double fl) {
  if (d.hold_end + d.fall < m || (d.hold_end + d.fall == m && d.fall > 0.0)) return;  // o(m) = 0
  if (m - d.hold_end >= fl) {
    d.fall = m - d.hold_end;
    mark_cut(d, id, "fall shortened");
    return;
  }
  d.hold_end = m - fl;
  d.fall = fl;
  if (d.hold_end < d.hold_begin) {  // no time left to hold the shift before m
    d.open = false;
    mark_cut(d, id, "dropped");
    return;
  }
  mark_cut(d, id, "hold shortened");
}

// d's profile is zero until m (d not joined from the previous detour).
void start_after(PlannedDetour& d, double m, int id, double fl) {
  if (d.hold_begin - d.rise > m || (d.hold_begin - d.rise == m && d.rise > 0.0)) return;  // o(m) = 0
  if (d.hold_begin - m >= fl) {
    d.rise = d.hold_begin - m;
    mark_cut(d, id, "rise shortened");
    return;
  }
  d.hold_begin = m + fl;
  d.rise = fl;
  if (d.hold_begin > d.hold_end) {  // no time left to hold the shift after m
    d.open = false;
    mark_cut(d, id, "dropped");
    return;
  }
  mark_cut(d, id, "hold shortened");
}

}  // namespace

std::size_t GuidancePlan::next_open(std::size_t k) const {
  std::size_t n = k + 1;
  while (n < detours_.size() && !detours_[n].open) ++n;
  return n;
}

std::size_t GuidancePlan::prev_open(std::size_t k) const {
  for (std::size_t j = k; j-- > 0;)
    if (detours_[j].open) return j;
  return detours_.size();
}

// The open detour before k, when it is joined to k, falls to zero over its own transition
// instead.
void GuidancePlan::unjoin_previous(std::size_t k) {
  const std::size_t p = prev_open(k);
  if (p < detours_.size() && detours_[p].joined_next) {
    detours_[p].joined_next = false;
    detours_[p].fall = std::clamp(t_.back() - detours_[p].hold_end, 0.0, transition_time(detours_[p].shift, opt_));
  }
}

// A detour that stops being open releases the transition joined to it: its neighbours fall to
// zero and rise from it instead, over their own transition times.
void GuidancePlan::release(std::size_t k) {
  unjoin_previous(k);
  if (detours_[k].joined_next) {
    detours_[k].joined_next = false;
    const std::size_t n = next_open(k);
    if (n < detours_.size())
      detours_[n].rise = std::clamp(detours_[n].hold_begin - t_.front(), 0.0, transition_time(detours_[n].shift, opt_));
  }
}

// Pin at m inside detour k's hold: one detour ending before m, one starting after it.
void GuidancePlan::split_hold(std::size_t k, double m, int id) {
  const double fl = opt_.min_transition;
  PlannedDetour& d = detours_[k];
  PlannedDetour b = d;
  d.joined_next = false;
  d.fall = transition_time(d.shift, opt_);
  d.conflict_end = std::min(d.conflict_end, m);
  b.conflict_begin = std::max(b.conflict_begin, m);
  b.rise = transition_time(b.shift, opt_);
  end_before(d, m, id, fl);
  start_after(b, m, id, fl);
  mark_cut(d, id, "split");
  mark_cut(b, id, "split");
  const bool a_open = d.open;
  detours_.insert(detours_.begin() + static_cast<long>(k) + 1, b);
  if (!a_open) unjoin_previous(k);  // d may have been joined from the previous detour
  if (!detours_[k + 1].open) release(k + 1);
}

// Pin at m against detour k: false when the pin leaves k's profile alone (zero there), or
// lies in the joined transition to the next detour (that detour sees it); else k is cut.
bool GuidancePlan::cut_at_pin(std::size_t k, double m, int id) {
  const double fl = opt_.min_transition;
  PlannedDetour& d = detours_[k];
  const std::size_t pk = prev_open(k), nk = next_open(k);
  const bool joined_in = pk < detours_.size() && detours_[pk].joined_next;
  const double s0 = joined_in ? detours_[pk].hold_end : d.hold_begin - d.rise;
  const double s1 = d.joined_next && nk < detours_.size() ? detours_[nk].hold_begin : d.hold_end + d.fall;
  // o(m) != 0: inside the support, or at its end when that is a hold (no fall) or joined
  const bool at_end = m == s1 && (d.joined_next || !(d.fall > 0.0));
  if (!(m > s0 && (m < s1 || at_end))) return false;
  if (m <= d.hold_begin && joined_in) {  // the joined transition from the previous detour
    PlannedDetour& p = detours_[pk];
    p.joined_next = false;
    p.fall = transition_time(p.shift, opt_);
    d.rise = transition_time(d.shift, opt_);
    end_before(p, m, id, fl);
    start_after(d, m, id, fl);
    mark_cut(p, id, "split");
    mark_cut(d, id, "split");
    if (!p.open) release(pk);
    if (!d.open) release(k);
  } else if (m <= d.hold_begin) {
    start_after(d, m, id, fl);
    if (!d.open) release(k);
  } else if (m >= d.hold_end && !d.joined_next) {
    end_before(d, m, id, fl);
    if (!d.open) release(k);
  } else if (m >= d.hold_end) {  // the joined transition to the next detour: seen from it
    return false;
  } else if (m >= d.conflict_begin && m <= d.conflict_end) {
    // The reference conflicts at the target itself (a blocked target): no detour can reach it,
    // and one would push the tool sideways beside the blade it is blocked by. The barrier rows
    // stop the tip at the grown envelope, as without guidance.
    d.open = false;
    mark_cut(d, id, "dropped (the target is inside its conflict)");
    release(k);
  } else {
    split_hold(k, m, id);
  }
  return true;
}

void GuidancePlan::apply_pins() {
  if (pins_.empty() || detours_.empty()) return;
  // One cut per pass, then every pin against the changed detours again, until none cuts.
  for (int pass = 0; pass < 1000; ++pass) {
    bool changed = false;
    for (const PlanPin& pin : pins_) {
      for (std::size_t k = 0; k < detours_.size() && !changed; ++k)
        if (detours_[k].open) changed = cut_at_pin(k, pin.t, pin.id);
      if (changed) break;
    }
    if (!changed) break;
  }
  build_profile();
}

// 6. Transitions under way where the reference rests are split there, meeting at rest.
void GuidancePlan::find_rests() {
  rests_.clear();
  if (!(opt_.rest_speed > 0.0)) return;
  const std::size_t n = p_.size();
  auto speed = [&](std::size_t j) {
    const std::size_t a = j > 0 ? j - 1 : 0, b = std::min(n - 1, j + 1);
    return b > a ? (p_[b] - p_[a]).norm() / (t_[b] - t_[a]) : 0.0;
  };
  for (std::size_t i = 0; i < n;) {
    if (!(speed(i) < opt_.rest_speed)) {
      ++i;
      continue;
    }
    std::size_t best = i, k = i;
    double bs = speed(i);
    for (; k < n && speed(k) < opt_.rest_speed; ++k)
      if (speed(k) < bs) {
        bs = speed(k);
        best = k;
      }
    if (best > 0 && best + 1 < n) rests_.push_back(t_[best]);  // the ends are no transitions' business
    i = k;
  }
}

// 6. A transition under way at a rest is split there, meeting at rest.
void GuidancePlan::split_at_rests() {
  if (rests_.empty() || pieces_.empty()) return;
  const std::vector<double>& rests = rests_;
  std::vector<Piece> out;
  for (const Piece& pc : pieces_) {
    if (pc.a == pc.b) {
      out.push_back(pc);
      continue;
    }
    Piece cur = pc;
    for (double r : rests) {
      if (!(r > cur.t0 + 0.5 * opt_.grid_step && r < cur.t1 - 0.5 * opt_.grid_step)) continue;
      const double u = (r - pc.t0) / (pc.t1 - pc.t0);
      const Eigen::Vector3d mid = pc.a + (pc.b - pc.a) * smoothstep5(u);
      out.push_back({cur.t0, r, cur.a, mid});
      cur.t0 = r;
      cur.a = mid;
    }
    out.push_back(cur);
  }
  if (out.size() == pieces_.size()) return;
  pieces_.swap(out);
  for (std::size_t i = 0; i < p_.size(); ++i) {
    Eigen::Vector3d o, od;
    offset(t_[i], o, od);
    planned_[i] = p_[i] + o;
  }
}

void GuidancePlan::build_profile() {
  pieces_.clear();
  auto add = [&](double t0, double t1, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    if (t1 - t0 > 1e-12) pieces_.push_back({t0, t1, a, b});
  };
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  const PlannedDetour* prev = nullptr;  // the previous open detour
  for (const PlannedDetour& d : detours_) {
    if (!d.open) continue;
    if (prev && prev->joined_next)
      add(prev->hold_end, d.hold_begin, prev->offset, d.offset);
    else
      add(d.hold_begin - d.rise, d.hold_begin, zero, d.offset);
    add(d.hold_begin, d.hold_end, d.offset, d.offset);
    if (!d.joined_next) add(d.hold_end, d.hold_end + d.fall, d.offset, zero);
    prev = &d;
  }
  planned_.resize(p_.size());
  for (std::size_t i = 0; i < p_.size(); ++i) {
    Eigen::Vector3d o, od;
    offset(t_[i], o, od);
    planned_[i] = p_[i] + o;
  }
}

void GuidancePlan::offset(double t, Eigen::Vector3d& o, Eigen::Vector3d& od) const {
  Eigen::Vector3d odd;
  offset(t, o, od, odd);
}

void GuidancePlan::offset(double t, Eigen::Vector3d& o, Eigen::Vector3d& od, Eigen::Vector3d& odd) const {
  o.setZero();
  od.setZero();
  odd.setZero();
  auto it = std::upper_bound(pieces_.begin(), pieces_.end(), t, [](double x, const Piece& p) { return x < p.t0; });
  if (it == pieces_.begin()) return;
  const Piece& pc = *(it - 1);
  if (t > pc.t1) return;
  const double T = pc.t1 - pc.t0, u = (t - pc.t0) / T;
  o = pc.a + (pc.b - pc.a) * smoothstep5(u);
  od = (pc.b - pc.a) * (smoothstep5_rate(u) / T);
  odd = (pc.b - pc.a) * (smoothstep5_accel(u) / (T * T));
}

double GuidancePlan::clock(double t, const Eigen::Vector3d& p, std::size_t& cursor) const {
  if (planned_.empty()) return t;
  std::size_t best = std::min(cursor, planned_.size() - 1);
  double bd = (p - planned_[best]).squaredNorm();
  const std::size_t end = std::min(planned_.size(), best + 41);  // 0.2 s ahead at the default grid
  for (std::size_t j = best + 1; j < end; ++j) {
    const double d = (p - planned_[j]).squaredNorm();
    if (d < bd) {
      bd = d;
      best = j;
    }
  }
  cursor = best;
  return std::min(t, t_[best] + opt_.lead);
}

std::size_t GuidancePlan::index(double t) const {
  const double u = (t - t_.front()) / opt_.grid_step;
  if (!(u > 0.0)) return 0;
  return std::min(t_.size() - 1, static_cast<std::size_t>(std::floor(u)));
}

bool GuidancePlan::pose_conflicts(std::size_t i, const Eigen::Vector3d& p, int* which) const {
  double worst = 0.0;
  bool hit = false;
  for (const Set& s : sets_) {
    const PlanBody& b = bodies_[s.body];
    // Cull: the body's segment farther from the set's centre than the set's bounding radius, or
    // proven outside along its whole length (segment_sigma.hpp).
    const bool turn = !rotations_.empty() && (b.a.squaredNorm() > 0.0 || b.b.squaredNorm() > 0.0);
    const Eigen::Vector3d ba = turn ? Eigen::Vector3d(rotations_[i] * b.a) : b.a;
    const Eigen::Vector3d bb = turn ? Eigen::Vector3d(rotations_[i] * b.b) : b.b;
    const Eigen::Vector3d A = p + ba, B = p + bb, d = bb - ba, c = s.se.center;
    const double dd = d.squaredNorm();
    const double u = dd > 0.0 ? std::clamp((c - A).dot(d) / dd, 0.0, 1.0) : 0.0;
    if ((A + u * d - c).squaredNorm() > s.reach * s.reach) continue;
    if (scaled_segment_distance2(s.se, A, B) > s.outside_d2) continue;
    // Exact along the segment: does it reach sigma <= 0 (segment_enters; sigma is convex along
    // it)? Only a caller asking which set is worst needs the smallest sigma itself.
    if (!which) {
      if (segment_enters(s.se, A, B)) return true;
      continue;
    }
    const double sg = segment_min_sigma(s.se, A, B, 1e-9).sigma;
    if (sg <= 0.0) {
      if (!hit || sg < worst) {
        worst = sg;
        *which = s.source;
      }
      hit = true;
    }
  }
  return hit;
}

bool GuidancePlan::window_clear(std::size_t i0, std::size_t i1, const Eigen::Vector3d& shift, std::size_t stride,
                                std::size_t* hint) const {
  // The grid point that failed last (hint, per thread) is tried first: neighbouring shifts fail
  // at the same place. The result does not depend on it.
  if (hint && *hint >= i0 && *hint <= i1 && pose_conflicts(*hint, p_[*hint] + shift)) return false;
  for (std::size_t i = i0; i <= i1; i += stride)
    if (pose_conflicts(i, p_[i] + shift)) {
      if (hint) *hint = i;
      return false;
    }
  return stride == 1 || !pose_conflicts(i1, p_[i1] + shift);
}

void GuidancePlan::plan_detour(PlannedDetour& d, const Eigen::Vector3d* prefer) const {
  const double t0 = t_.front(), t1 = t_.back();
  d.hold_begin = std::max(d.hold_begin, t0);
  d.hold_end = std::min(d.hold_end, t1);
  const std::size_t i0 = index(d.hold_begin), i1 = std::max(i0, index(d.hold_end));
  Eigen::Vector3d m = p_[i1] - p_[i0];
  if (m.norm() < 1e-9) m = p_[std::min(i1 + 1, p_.size() - 1)] - p_[i0 > 0 ? i0 - 1 : 0];
  if (m.norm() < 1e-9) m = Eigen::Vector3d::UnitX();
  m.normalize();
  Eigen::Vector3d e1 = m.cross(Eigen::Vector3d::UnitZ());
  if (e1.norm() < 1e-6) e1 = m.cross(Eigen::Vector3d::UnitX());
  e1.normalize();
  const Eigen::Vector3d e2 = m.cross(e1);
  // Candidates: a circle across the path and, when a super-ellipsoid is known, a circle in the
  // plane of its two longest semi-axes (round the blade's rim within its own surface).
  std::vector<Eigen::Vector3d> dirs;
  for (int k = 0; k < opt_.directions; ++k) {
    const double a = 2.0 * std::numbers::pi * k / opt_.directions;
    dirs.push_back(std::cos(a) * e1 + std::sin(a) * e2);
  }
  if (d.superellipsoid >= 0) {
    const SuperEllipsoid& se = sets_[static_cast<std::size_t>(d.superellipsoid) * bodies_.size()].se;
    const int nrm = se.shortest_axis();
    const Eigen::Vector3d f1 = se.rotation.col((nrm + 1) % 3), f2 = se.rotation.col((nrm + 2) % 3);
    for (int k = 0; k < opt_.directions; ++k) {
      const double a = 2.0 * std::numbers::pi * k / opt_.directions;
      dirs.push_back(std::cos(a) * f1 + std::sin(a) * f2);
    }
  }
  double best = -1.0;
  Eigen::Vector3d best_dir = Eigen::Vector3d::Zero();
  std::vector<double> shift_of(dirs.size(), -1.0);
  // The smallest clear shift along direction k (-1: none up to max_offset). Independent per
  // direction, so the directions are split over two threads (the result does not depend on it).
  auto search = [&](std::size_t k, std::size_t* hint) {
    const Eigen::Vector3d& dir = dirs[k];
    double s = 0.0;
    bool found = false;
    while (s <= opt_.max_offset) {
      // every 4th grid point first (cheap to fail), then all of them
      if (window_clear(i0, i1, s * dir, 4, hint) && window_clear(i0, i1, s * dir, 1, hint)) {
        found = true;
        break;
      }
      s += opt_.offset_step;
    }
    if (!found) return;
    double lo = std::max(0.0, s - opt_.offset_step), hi = s;  // hi clear; lo not (or 0)
    if (lo > 0.0 || !window_clear(i0, i1, Eigen::Vector3d::Zero(), 1, hint))
      while (hi - lo > opt_.offset_tolerance) {
        const double mid = 0.5 * (lo + hi);
        (window_clear(i0, i1, mid * dir, 1, hint) ? hi : lo) = mid;
      }
    shift_of[k] = hi;
  };
  {
    std::size_t hint_a = i0, hint_b = i0;
    std::thread other([&] {
      for (std::size_t k = 1; k < dirs.size(); k += 2) search(k, &hint_b);
    });
    for (std::size_t k = 0; k < dirs.size(); k += 2) search(k, &hint_a);
    other.join();
  }
  // The smallest shift; with `prefer` (the previous detour's shift), the smallest shift plus
  // the transition from it, so that a joined transition is short.
  double best_cost = 0.0;
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    if (shift_of[k] < 0.0) continue;
    const double cost = shift_of[k] + (prefer ? (shift_of[k] * dirs[k] - *prefer).norm() : 0.0);
    if (best < 0.0 || cost < best_cost) {
      best = shift_of[k];
      best_cost = cost;
      best_dir = dirs[k];
    }
  }
  d.open = best >= 0.0;
  d.shift = d.open ? best : 0.0;
  d.offset = d.shift * best_dir;
  d.opposite_shift = -1.0;
  if (d.open)
    for (std::size_t k = 0; k < dirs.size(); ++k)
      if (shift_of[k] >= 0.0 && dirs[k].dot(best_dir) < 0.0 && (d.opposite_shift < 0.0 || shift_of[k] < d.opposite_shift))
        d.opposite_shift = shift_of[k];
  // Transitions: as long as the shift needs, cut short only by the reference's ends.
  const double T = transition_time(d.shift, opt_);
  d.rise = std::clamp(d.hold_begin - t0, 0.0, T);
  d.fall = std::clamp(t1 - d.hold_end, 0.0, T);
}

}  // namespace fg

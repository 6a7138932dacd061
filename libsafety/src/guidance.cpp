#include "safety/guidance.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace fg {

namespace {
double sigmoid_magnitude(double eta, double tau, double t) {
  return eta * (2.0 / (1.0 + std::exp(-tau * t)) - 1.0);  // eq. 19
}
}  // namespace

namespace {
// Eq. 18's score of local axis i for the reference at p1 with velocity v1: beta |d_i| / eta_i +
// (1 - beta) |v_i| / sum_j |v_j| (j over the two in-plane axes), or with the signs kept
// (signed = true: the GuidanceSign::score reading of the sign).
double eq18_score(const SuperEllipsoid& judge, const Eigen::Vector3d& p1, const Eigen::Vector3d& v1, double beta,
                  int i, bool signed_terms) {
  const int normal = judge.shortest_axis();
  const Eigen::Vector3d d = judge.rotation.transpose() * (p1 - judge.center);  // (p1-p0).R_i
  const Eigen::Vector3d vl = judge.rotation.transpose() * v1;                  // v_i1
  double vsum = 0.0;
  for (int a = 0; a < 3; ++a)
    if (a != normal) vsum += std::abs(vl[a]);
  const double di = signed_terms ? d[i] : std::abs(d[i]), vi = signed_terms ? vl[i] : std::abs(vl[i]);
  return beta * di / judge.semi_axes[i] + (1.0 - beta) * (vsum > 0.0 ? vi / vsum : 0.0);  // eq. 18
}
}  // namespace

void guidance_direction(const SuperEllipsoid& judge, const Eigen::Vector3d& p1, const Eigen::Vector3d& v1,
                        double beta, GuidanceEvent& ev) {
  const int normal = judge.shortest_axis();
  const Eigen::Vector3d d = judge.rotation.transpose() * (p1 - judge.center);
  const Eigen::Vector3d vl = judge.rotation.transpose() * v1;
  int best = -1;
  for (int i = 0; i < 3; ++i) {
    ev.L[i] = 0.0;
    if (i == normal) continue;
    ev.L[i] = eq18_score(judge, p1, v1, beta, i, false);
    if (best < 0 || ev.L[i] > ev.L[best]) best = i;
  }
  ev.axis = best;
  ev.sign = d[best] != 0.0 ? (d[best] > 0 ? 1.0 : -1.0) : (vl[best] < 0.0 ? -1.0 : 1.0);
  ev.direction_a = ev.sign * judge.rotation.col(best);
}

namespace {
// p with its coordinate along J's shortest semi-axis (the surface normal) set to 0.
Eigen::Vector3d in_plane(const SuperEllipsoid& judge, const Eigen::Vector3d& p) {
  const int nrm = judge.shortest_axis();
  return p - judge.rotation.col(nrm) * judge.local(p)[nrm];
}

bool inside_any(const std::vector<SuperEllipsoid>& sets, const Eigen::Vector3d& p) {
  for (const auto& J : sets)
    if (J.sigma(p) <= 0.0) return true;
  return false;
}

double rim_distance(const std::vector<SuperEllipsoid>& sets, const Eigen::Vector3d& start,
                    const Eigen::Vector3d& dir, double step, double max_distance) {
  double s = 0.0;
  while (s < max_distance && inside_any(sets, start + s * dir)) s += step;
  return s;
}
}  // namespace

ForceGuidance::ForceGuidance(const std::vector<SuperEllipsoid>& envelope, const GuidanceOptions& opt)
    : opt_(opt), env_(envelope), track_(envelope.size()) {
  if (!(opt.beta >= 0.0 && opt.beta <= 1.0)) throw std::invalid_argument("guidance: beta must be in [0, 1]");
  if (!(opt.eta_a >= 0.0) || !(opt.eta_b >= 0.0) || !(opt.tau > 0.0) || !(opt.b_duration >= 0.0) ||
      !(opt.max_a_duration > 0.0) || !(opt.shortest_gain >= 0.0) || !(opt.other_gain >= 0.0))
    throw std::invalid_argument("guidance: force bounds, durations and gains must be >= 0 (tau > 0)");
  judge_.reserve(env_.size());
  for (const auto& se : env_) judge_.push_back(se.enlarged(opt.shortest_gain, opt.other_gain));
}

// The reference entered judgment set i at p_ref (eqs. 17-18): the event, with its axis, sign and
// F_a bound.
GuidanceEvent ForceGuidance::start_event(std::size_t i, double t, const Eigen::Vector3d& p_ref,
                                         const Eigen::Vector3d& v_ref) const {
  const SuperEllipsoid& J = judge_[i];
  GuidanceEvent ev;
  ev.superellipsoid = static_cast<int>(i);
  ev.p1 = p_ref;
  ev.t1 = t;
  const Eigen::Vector3d S = J.rotation.col(J.shortest_axis());
  const double vn = v_ref.norm();
  const double c = vn > 0.0 ? std::clamp(v_ref.dot(S) / vn, -1.0, 1.0) : 0.0;
  ev.theta_deg = std::acos(c) * 180.0 / std::numbers::pi;  // eq. 17
  ev.guided = vn > 0.0 && !(ev.theta_deg > opt_.theta_low && ev.theta_deg < opt_.theta_high);
  if (ev.guided) {
    guidance_direction(J, p_ref, v_ref, opt_.beta, ev);
    {
      const Eigen::Vector3d start = in_plane(J, p_ref), axis = J.rotation.col(ev.axis);
      ev.rim_plus = rim_distance(judge_, start, axis, opt_.rim_step, opt_.rim_max);
      ev.rim_minus = rim_distance(judge_, start, -axis, opt_.rim_step, opt_.rim_max);
    }
    if (opt_.sign == GuidanceSign::velocity) {
      const double vi = J.rotation.col(ev.axis).dot(v_ref);
      if (vi != 0.0) {
        ev.sign = vi > 0.0 ? 1.0 : -1.0;
        ev.direction_a = ev.sign * J.rotation.col(ev.axis);
      }
    } else if (opt_.sign == GuidanceSign::score) {
      const double sc = eq18_score(J, p_ref, v_ref, opt_.beta, ev.axis, true);
      if (sc != 0.0) {
        ev.sign = sc > 0.0 ? 1.0 : -1.0;
        ev.direction_a = ev.sign * J.rotation.col(ev.axis);
      }
    } else if (opt_.sign == GuidanceSign::surface_rim) {
      // The nearer rim of the surface: both ways along R_axis from p1's in-plane projection
      // until outside every judgment set (the super-ellipsoids of one surface overlap).
      const Eigen::Vector3d axis = J.rotation.col(ev.axis);
      if (ev.rim_plus != ev.rim_minus) {
        ev.sign = ev.rim_plus < ev.rim_minus ? 1.0 : -1.0;
        ev.direction_a = ev.sign * axis;
      }
    }
  }
  ev.eta_a = opt_.eta_a;
  if (ev.guided && opt_.rim_stiffness > 0.0) {
    const double rim = ev.sign > 0.0 ? ev.rim_plus : ev.rim_minus;
    ev.eta_a = std::min(opt_.eta_a, opt_.rim_stiffness * (rim + opt_.rim_margin));
  }
  return ev;
}

// Whether F_a of event ev on judgment set J has reached its end (GuidanceOptions::end) with the
// robot at p.
bool ForceGuidance::a_finished(Track& tr, const GuidanceEvent& ev, const SuperEllipsoid& J, const Eigen::Vector3d& p) const {
  bool done_a = false;
  if (opt_.end == GuidanceEnd::cleared) {
    const int nrm = J.shortest_axis();
    const double side1 = J.local(ev.p1)[nrm], side = J.local(p)[nrm];
    done_a =
        side * side1 < 0.0 && std::abs(side) >= J.semi_axes[nrm] && !inside_any(judge_, in_plane(J, p));
  } else if (opt_.end == GuidanceEnd::passed) {
    // p2: the robot is on the far side of the surface's mid-plane from p1 and beside the
    // surface (its projection outside every judgment set), or clear of the rim laterally.
    const int nrm = J.shortest_axis();
    const double side1 = J.local(ev.p1)[nrm], side = J.local(p)[nrm];
    done_a = side * side1 <= 0.0 && !inside_any(judge_, in_plane(J, p));
  } else if (opt_.end == GuidanceEnd::beside_rim) {
    // p2: the robot's projection onto J's mid-plane is outside every judgment set, i.e.
    // the robot is beside the surface, past its rim.
    done_a = !inside_any(judge_, in_plane(J, p));
  } else {
    const bool robot_outside = J.sigma(p) > 0.0;
    if (!robot_outside) tr.robot_inside = true;
    const bool left = tr.robot_inside && robot_outside;
    // A robot lagging the reference may pass the rim without ever entering J: count that too.
    const Eigen::Vector3d ql = J.local(p);
    const int nrm = J.shortest_axis();
    const bool past_rim = robot_outside && ev.sign * ql[ev.axis] >= J.semi_axes[ev.axis] &&
                          std::abs(ql[nrm]) <= J.semi_axes[nrm];
    done_a = left || past_rim;
  }
  return done_a;
}

Eigen::Vector3d ForceGuidance::update(double t, const Eigen::Vector3d& p_ref, const Eigen::Vector3d& v_ref,
                                      const Eigen::Vector3d& p) {
  Eigen::Vector3d F = Eigen::Vector3d::Zero();
  active_a_.setZero();
  for (std::size_t i = 0; i < env_.size(); ++i) {
    Track& tr = track_[i];
    const SuperEllipsoid& J = judge_[i];
    const bool ref_outside = J.sigma(p_ref) > 0.0;
    if (tr.phase == Phase::waiting) {
      if (tr.seen_prev && tr.prev_outside && !ref_outside) {
        GuidanceEvent ev = start_event(i, t, p_ref, v_ref);
        tr.event = static_cast<int>(events_.size());
        events_.push_back(ev);
        tr.phase = ev.guided ? Phase::a : Phase::done;  // once per super-ellipsoid (Remark 3)
      }
      tr.seen_prev = true;
      tr.prev_outside = ref_outside;
    }
    if (tr.phase == Phase::a) {
      GuidanceEvent& ev = events_[tr.event];
      const bool done_a = a_finished(tr, ev, J, p);
      if (done_a || t - ev.t1 >= opt_.max_a_duration) {
        ev.t2 = t;
        ev.p2 = p;
        const double vn = v_ref.norm();
        ev.direction_b = vn > 0.0 ? Eigen::Vector3d(v_ref / vn) : Eigen::Vector3d::Zero();
        tr.phase = Phase::b;
      } else {
        F += sigmoid_magnitude(ev.eta_a, opt_.tau, t - ev.t1) * ev.direction_a;
        active_a_ += ev.direction_a;
      }
    }
    if (tr.phase == Phase::b) {
      GuidanceEvent& ev = events_[tr.event];
      if (t - ev.t2 >= opt_.b_duration) {
        ev.tb_end = t;
        tr.phase = Phase::done;
      } else {
        F += sigmoid_magnitude(opt_.eta_b, opt_.tau, t - ev.t2) * ev.direction_b;
      }
    }
  }
  return F;
}

}  // namespace fg

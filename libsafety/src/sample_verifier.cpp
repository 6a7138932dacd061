#include "sample_verifier.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <numeric>
#include <Eigen/Geometry>
#include <kdl/chain.hpp>

#include "geometry/clearance.hpp"

namespace fg {

namespace {
// The verdict's sets: every body's capsule as it is (its radius, no clearance), so that "inside"
// means the body may touch the envelope itself.
WholeBodyOptions surface_options(WholeBodyOptions o) {
  o.clearance = 0.0;
  return o;
}
}  // namespace

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double JointHermite::variation(int j, double u0, double u1) const {
  // dq/du = A u^2 + B u + C
  const double A = 6 * q0[j] + 3 * m0[j] - 6 * q1[j] + 3 * m1[j];
  const double B = -6 * q0[j] - 4 * m0[j] + 6 * q1[j] - 2 * m1[j];
  const double C = m0[j];
  double roots[2];
  int n = 0;
  if (A != 0.0) {
    const double disc = B * B - 4 * A * C;
    if (disc > 0.0) {
      const double r = std::sqrt(disc);
      roots[0] = (-B - r) / (2 * A);
      roots[1] = (-B + r) / (2 * A);
      if (roots[0] > roots[1]) std::swap(roots[0], roots[1]);
      n = 2;
    }
  } else if (B != 0.0) {
    roots[0] = -C / B;
    n = 1;
  }
  // Rounding of a root moves it a little: the variation through a nearby point differs by
  // second order there (the derivative vanishes), covered by the relative raise below.
  double tv = 0.0, x = at(j, u0), scale = std::abs(x);
  for (int i = 0; i < n; ++i)
    if (roots[i] > u0 && roots[i] < u1) {
      const double y = at(j, roots[i]);
      tv += std::abs(y - x);
      scale = std::max(scale, std::abs(y));
      x = y;
    }
  const double y = at(j, u1);
  tv += std::abs(y - x);
  scale = std::max(scale, std::abs(y));
  return tv * (1.0 + 1e-9) + 1e-14 * (scale + std::abs(m0[j]) + std::abs(m1[j]));
}

void body_axis_radii(const FrankaFrames& f0, const FrankaFrames& f1, const BodyCapsule& cap, const double tv[7],
                     double R[7]) {
  const int J = std::min(cap.frame, 7);
  const FrankaFrames* fr[2] = {&f0, &f1};
  double r[2][7];
  for (int a = 0; a < 2; ++a) {
    const Eigen::Vector3d A = fr[a]->point(cap.frame, cap.a), B = fr[a]->point(cap.frame, cap.b);
    for (int j = 1; j <= J; ++j) {
      const Eigen::Vector3d z = fr[a]->R[j].col(2);
      r[a][j - 1] = std::max(z.cross(A - fr[a]->o[j]).norm(), z.cross(B - fr[a]->o[j]).norm());
    }
  }
  double tail = 0.0;  // sum_{i > j} R[i] tv[i]
  for (int j = 6; j >= 0; --j) {
    if (j >= J) {
      R[j] = 0.0;
      continue;
    }
    R[j] = (std::min(r[0][j], r[1][j]) + tail) * (1.0 + 1e-9) + 1e-12;
    tail += R[j] * tv[j];
  }
}

BodyVerifier::BodyVerifier(const std::vector<SuperEllipsoid>& envelope, const FrankaModel& model,
                           const FilterOptions& opt, double clearance)
    : model_(model), envelope_(envelope), wb_(envelope, surface_options(opt.whole_body), clearance),
      substeps_(opt.check_substeps) {
  model_.chain = std::make_shared<const KDL::Chain>(*model.chain);
  const int np = wb_.pairs();
  gauge_.assign(np, 0.0);
  prev_gauge_.assign(np, 0.0);
  s_min_.resize(np);
  for (int k = 0; k < np; ++k) s_min_[k] = wb_.pair_s_min(k);
  hint_.assign(np, -1.0);
  need_.assign(np, 0);
  sub_frames_.resize(std::max(substeps_, 1));
  sub_gauge_.resize(std::max(substeps_, 1) + 1);
  sub_tv_.resize(7 * static_cast<std::size_t>(std::max(substeps_, 1)));
  const std::size_t nc = wb_.capsules().size();
  period_inside_t_.assign(nc, -1.0);
  period_inside_sigma_.assign(nc, 0.0);
  period_inside_se_.assign(nc, -1);
  worst_q_.assign(nc, Vector7d::Zero());
  worst_t_.assign(nc, -1.0);
}

void BodyVerifier::check(const FilterSample* prev, double dt, FilterSample& s, FilterResult& res) {
  franka_frames(model_, Vector7d(s.q.head<7>()), frames_);
  const BodyCheck c = wb_.check(frames_, &res.body_min);
  const std::size_t n = wb_.capsules().size();
  if (res.body_min.size() != n) {
    res.body_min.assign(n, std::numeric_limits<double>::infinity());
    res.body_inside_samples.assign(n, 0);
    res.body_first_inside_t.assign(n, -1.0);
    res.body_clearance.assign(n, std::numeric_limits<double>::infinity());
  }
  if (res.body_clearance_between.size() != n) {
    res.body_clearance_between.assign(n, std::numeric_limits<double>::infinity());
    res.body_inside_between.assign(n, 0);
    res.body_first_inside_superellipsoid.assign(n, -1);
  }
  {  // per pair: G = 1 + lb / s_min <= the gauge on the axis (lb <= (g - 1) s_min), less rounding
    const std::vector<double>& lb = wb_.pair_distance_lower_bounds();
    for (std::size_t k = 0; k < gauge_.size(); ++k) gauge_[k] = 1.0 + lb[k] / s_min_[k] - 1e-12;
  }
  std::fill(period_inside_t_.begin(), period_inside_t_.end(), -1.0);
  if (prev && have_prev_) between(*prev, dt, s, res);
  for (std::size_t i = 0; i < n; ++i) {
    res.body_min[i] = std::min(res.body_min[i], c.capsule_min[i]);
    if (c.capsule_clearance[i] < res.body_clearance[i] || worst_t_[i] < 0.0) {
      worst_q_[i] = s.q.head<7>();
      worst_t_[i] = s.t;
    }
    res.body_clearance[i] = std::min(res.body_clearance[i], c.capsule_clearance[i]);
    res.body_clearance_between[i] = std::min(res.body_clearance_between[i], c.capsule_clearance[i]);
    const bool between_inside = period_inside_t_[i] >= 0.0;
    if (between_inside && !c.capsule_inside[i]) ++res.body_inside_between[i];  // caught only between samples
    if ((c.capsule_inside[i] || between_inside) && res.body_inside_samples[i]++ == 0) {
      // the period comes before its sample
      res.body_first_inside_t[i] = between_inside ? period_inside_t_[i] : s.t;
      res.body_first_inside_superellipsoid[i] = between_inside ? period_inside_se_[i] : c.capsule_inside_superellipsoid[i];
    }
  }
  s.h_body_min = c.h_min;
  s.body_argmin = c.capsule;
  s.body_inside = c.inside;
  s.body_inside_capsule = c.inside_capsule;
  s.body_inside_superellipsoid = c.inside_superellipsoid;
  s.body_inside_sigma = c.inside_sigma;
  for (std::size_t i = 0; i < n; ++i)  // the period's deepest point, as the tip's `enters`
    if (period_inside_t_[i] >= 0.0 && (!s.body_inside || period_inside_sigma_[i] < s.body_inside_sigma)) {
      s.body_inside = true;
      s.body_inside_capsule = static_cast<int>(i);
      s.body_inside_superellipsoid = period_inside_se_[i];
      s.body_inside_sigma = period_inside_sigma_[i];
    }
  prev_frames_ = frames_;
  std::swap(gauge_, prev_gauge_);
  have_prev_ = true;
}

void BodyVerifier::between(const FilterSample& prev, double dt, const FilterSample& s, FilterResult& res) {
  const JointHermite h(Vector7d(prev.q.head<7>()), Vector7d(prev.dq.head<7>()), Vector7d(s.q.head<7>()),
                       Vector7d(s.dq.head<7>()), dt);
  double tv[7];
  for (int j = 0; j < 7; ++j) tv[j] = h.variation(j, 0.0, 1.0);
  const std::vector<BodyCapsule>& caps = wb_.capsules();
  const int nse = wb_.superellipsoids(), N = substeps_;
  bool frames_done = false;
  for (int ci = 0; ci < static_cast<int>(caps.size()); ++ci) {
    double R[7];
    body_axis_radii(prev_frames_, frames_, caps[ci], tv, R);
    double reach = 0.0;
    for (int j = 0; j < 7; ++j) reach += R[j] * tv[j];
    double clear = std::numeric_limits<double>::infinity();
    for (int i = 0; i < nse; ++i) {
      const int k = ci * nse + i;
      const double lower = period_lower_bound(prev_gauge_[k], gauge_[k], reach / s_min_[k] * (1.0 + 1e-12));
      if (lower > 1.0 + 1e-9 || N < 2) {  // outside the grown set over the whole period
        const double d = (lower - 1.0) * s_min_[k];  // (g - 1) s_min, shaved alike
        clear = std::min(clear, d - 1e-12 * std::abs(d));
        continue;
      }
      // Evaluated at the between-sample points u = j / N: their frames once per period.
      if (!frames_done) {
        for (int j = 1; j < N; ++j) franka_frames(model_, h.at(static_cast<double>(j) / N), sub_frames_[j]);
        for (int j = 0; j < N; ++j)
          for (int m = 0; m < 7; ++m)
            sub_tv_[7 * j + m] = h.variation(m, static_cast<double>(j) / N, static_cast<double>(j + 1) / N);
        frames_done = true;
      }
      const SuperEllipsoid& se = wb_.barrier_set(k);
      const double e = 1.0 / (2.0 * se.exponent);
      sub_gauge_[0] = prev_gauge_[k];
      sub_gauge_[N] = gauge_[k];
      for (int j = 1; j < N; ++j) {
        const Eigen::Vector3d A = sub_frames_[j].point(caps[ci].frame, caps[ci].a);
        const Eigen::Vector3d B = sub_frames_[j].point(caps[ci].frame, caps[ci].b);
        const SegmentSigma ss = segment_min_sigma(se, A, B, 1e-10, hint_[k]);
        hint_[k] = ss.s;
        ++between_evals_;
        sub_gauge_[j] = std::pow(std::max(ss.sigma + 1.0, 0.0), e) * (1.0 - 1e-12);
        if (ss.sigma < 0.0 && ss.sigma < -sigma_tolerance(se, ss.p) &&
            (period_inside_t_[ci] < 0.0 || ss.sigma < period_inside_sigma_[ci])) {
          if (period_inside_t_[ci] < 0.0) period_inside_t_[ci] = prev.t + dt * static_cast<double>(j) / N;
          period_inside_sigma_[ci] = ss.sigma;
          period_inside_se_[ci] = i;
        }
      }
      // The bound again over each sub-interval [u_j, u_j+1]: R holds over the whole period.
      double g = std::numeric_limits<double>::infinity();
      for (int j = 0; j < N; ++j) {
        double r = 0.0;
        for (int m = 0; m < 7; ++m) r += R[m] * sub_tv_[7 * j + m];
        g = std::min(g, period_lower_bound(sub_gauge_[j], sub_gauge_[j + 1], r / s_min_[k] * (1.0 + 1e-12)));
      }
      const double d = (g - 1.0) * s_min_[k];
      clear = std::min(clear, d - 1e-12 * std::abs(d));
    }
    res.body_clearance_between[ci] = std::min(res.body_clearance_between[ci], clear);
  }
}

void BodyVerifier::finish(FilterResult& res) {
  const std::vector<BodyCapsule>& caps = wb_.capsules();
  res.body_clearance_exact.assign(caps.size(), std::numeric_limits<double>::infinity());
  res.body_clearance_exact_t.assign(caps.size(), -1.0);
  FrankaFrames fr;
  std::vector<std::pair<double, int>> order(envelope_.size());
  for (std::size_t c = 0; c < caps.size(); ++c) {
    if (worst_t_[c] < 0.0) continue;
    franka_frames(model_, worst_q_[c], fr);
    const Eigen::Vector3d A = fr.point(caps[c].frame, caps[c].a), B = fr.point(caps[c].frame, caps[c].b);
    // nearest first by the cheap bound; a super-ellipsoid whose bound exceeds the best distance
    // found cannot hold the minimum
    for (std::size_t i = 0; i < envelope_.size(); ++i)
      order[i] = {segment_distance_lower_bound(envelope_[i], A, B), static_cast<int>(i)};
    std::sort(order.begin(), order.end());
    double best = std::numeric_limits<double>::infinity();
    for (const auto& [lb, i] : order) {
      if (lb - caps[c].radius >= best) break;
      const ClearanceResult g = segment_superellipsoid_clearance(A, B, envelope_[i]);
      best = std::min(best, g.lower_bound - caps[c].radius);
    }
    res.body_clearance_exact[c] = best;
    res.body_clearance_exact_t[c] = worst_t_[c];
  }
}

}  // namespace fg

// Private to libsafety: the verdict's per-sample figures of a filter run (filter.hpp), apart
// from the control: the tip's (TipCheck), the whole body's (BodyVerifier), and the thread that
// computes them beside the control loop (SampleVerifier).
#pragma once
#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "safety/barrier.hpp"
#include "safety/filter.hpp"
#include "safety/franka_bodies.hpp"
#include "safety/franka_model.hpp"
#include "safety/whole_body_rows.hpp"

namespace fg {

// CPU time of the calling thread (s): what the control loop costs on a core of its own, apart
// from preemption by other processes (the wall-clock step times include it).
double thread_cpu_seconds();

// The samples' whole-body check, the verdict's (not the rows'): its own WholeBodyRows, so that
// its scratch (pair hints, D_u) is not shared with the QP's rows and it can run on another
// thread than the loop (SampleVerifier); the link frames from each sample's q, on its
// own copy of the model's KDL chain: KDL's Joint::pose caches its last angle and pose in mutable
// members, so one chain must not be evaluated by two threads (found: a shared chain gave the
// threaded check other minima than the inline one).
//
// Between two samples the bodies follow the joint-space cubic Hermite through both samples' q
// and dq (JointHermite). A capsule's axis moves over the period by at most
// sum_j R_j TV_j (body_axis_radii): so, with G_a and G_b lower bounds of a pair's gauge
// (sigma + 1)^(1/2n) on the axis at the two samples and the gauge 1/s_min-Lipschitz (barrier.hpp),
// the gauge stays >= period_lower_bound(G_a, G_b, sum_j R_j TV_j / s_min) over the whole period.
// A pair whose bound is above 1 is outside its grown set throughout (no evaluation); the others
// are evaluated at the check_substeps - 1 points u = j / check_substeps (forward kinematics at
// the interpolated q), where a point inside counts as the sample's (the period ending there),
// and their bound is taken again over each sub-interval. res.body_clearance_between gets the
// resulting certified bound per capsule (docs/filter.md "Between samples").
class BodyVerifier {
 public:
  BodyVerifier(const std::vector<SuperEllipsoid>& envelope, const FrankaModel& model, const FilterOptions& opt,
               double clearance);
  // Whole-body figures of the sample's state into s (h_body_min, ...) and of the period from
  // prev (nullptr: the first sample) to s, dt long; also updates res's per-capsule minima and
  // counts (samples taken in order, each with its predecessor).
  void check(const FilterSample* prev, double dt, FilterSample& s, FilterResult& res);
  // After the last sample: per capsule, the exact clearance (GJK, geometry/clearance.hpp) at the
  // sample where its certified bound was smallest (res.body_clearance_exact, _t).
  void finish(FilterResult& res);
  // Pairs evaluated at between-sample points so far (one per pair and point).
  long between_evaluations() const { return between_evals_; }
  const WholeBodyRows& rows() const { return wb_; }

 private:
  void between(const FilterSample& prev, double dt, const FilterSample& s, FilterResult& res);
  FrankaModel model_;  // chain deep-copied
  std::vector<SuperEllipsoid> envelope_;
  WholeBodyRows wb_;
  std::vector<Vector7d> worst_q_;  // per capsule: q at the sample of its smallest certified bound
  std::vector<double> worst_t_;    // and its time (-1: none yet)
  FrankaFrames frames_, prev_frames_;
  int substeps_ = 1;
  bool have_prev_ = false;
  std::vector<double> gauge_, prev_gauge_;  // per pair: a lower bound of the gauge on the axis at the sample
  std::vector<double> s_min_;               // per pair: the grown set's smallest semi-axis
  std::vector<double> hint_;                // per pair: segment_min_sigma's hint at between-sample points
  std::vector<FrankaFrames> sub_frames_;    // the period's between-sample points' frames (when needed)
  std::vector<char> need_;                  // per pair: evaluated on this period
  std::vector<double> sub_gauge_;           // one pair's gauge bounds at u = j / N, j = 0..N
  std::vector<double> sub_tv_;              // the period's joint variations per sub-interval (7 per)
  // per capsule: this period's first inside point (time, superellipsoid, sigma), -1: none
  std::vector<double> period_inside_t_, period_inside_sigma_;
  std::vector<int> period_inside_se_;
  long between_evals_ = 0;
};

// Joint-space cubic Hermite through (q0, dq0) at u = 0 and (q1, dq1) at u = 1, over a period dt
// (u = (t - t0) / dt): the bodies' motion between two samples.
struct JointHermite {
  Vector7d q0, q1, m0, m1;  // m = dt dq (rad)
  JointHermite(const Vector7d& q0_, const Vector7d& dq0, const Vector7d& q1_, const Vector7d& dq1, double dt)
      : q0(q0_), q1(q1_), m0(dt * dq0), m1(dt * dq1) {}
  double at(int j, double u) const {
    const double h00 = 2 * u * u * u - 3 * u * u + 1, h10 = u * u * u - 2 * u * u + u;
    const double h01 = -2 * u * u * u + 3 * u * u, h11 = u * u * u - u * u;
    return h00 * q0[j] + h10 * m0[j] + h01 * q1[j] + h11 * m1[j];
  }
  Vector7d at(double u) const {
    Vector7d q;
    for (int j = 0; j < 7; ++j) q[j] = at(j, u);
    return q;
  }
  // An upper bound (rad) on the total variation of joint j over [u0, u1] (0 <= u0 <= u1 <= 1):
  // the cubic is monotone between the roots of its derivative, so the variation is the sum of
  // |differences| at u0, the roots inside and u1; raised for rounding.
  double variation(int j, double u0, double u1) const;
};

// Per-joint bounds for the motion bound above: R[j] (m; j = 0..6 for joints 1..7, 0 for joints
// after the capsule's frame) bounds the distance from every point of the capsule's axis to
// joint j + 1's axis at every configuration of a joint-space path through the configurations
// of frames f0 and f1, along which joint i + 1 varies by at most tv[i] in total. Then every axis
// point moves by at most sum_j R[j] TV_j between any two configurations of the path, TV_j the
// variation of joint j + 1 between them (|dp/dt| <= sum_j dist(p, axis j) |dq_j / dt|).
// The last joint J moving the capsule turns it rigidly: R[J] = its ends' larger distance to
// that axis (distance to a line is convex along the axis), the smaller of the two
// configurations'. Before it, the distance to axis j changes only through joints after j, by at
// most the point's motion relative to frame j: R[j] = min over f0, f1 of the ends' larger
// distance + sum_{i > j} R[i] tv[i]. Raised by a relative 1e-9 and 1e-12 m for rounding.
void body_axis_radii(const FrankaFrames& f0, const FrankaFrames& f1, const BodyCapsule& cap, const double tv[7],
                     double R[7]);

// The smallest value a function can take over an interval where it is >= a - f and >= b - g,
// f, g >= 0 with f + g <= s (a, b: lower bounds at the two ends; f, g: how far it can fall from
// each, the motion from that end times a Lipschitz constant): (a + b - s) / 2 when
// |a - b| <= s, else max(a, b) - s.
inline double period_lower_bound(double a, double b, double s) {
  return std::abs(a - b) <= s ? 0.5 * (a + b - s) : std::max(a, b) - s;
}

// The tip's figures of one sample (filter.hpp): h_min and its argmin, entering, and the
// between-sample points of the period ending at s (cubic Hermite through both samples).
class TipCheck {
 public:
  TipCheck(const std::vector<SuperEllipsoid>& env, int substeps)
      : env_(env), smin_(env.size()), sigma_(env.size()), between_(substeps), substeps_(substeps) {
    for (std::size_t i = 0; i < env.size(); ++i) smin_[i] = env[i].semi_axes.minCoeff();
  }
  void run(const FilterSample* prev, double dt, FilterSample& s) {
    const int nse = static_cast<int>(env_.size());
    s.h_min = std::numeric_limits<double>::infinity();
    for (int i = 0; i < nse; ++i) {
      sigma_[i] = env_[i].sigma(s.p);
      if (sigma_[i] < s.h_min) {
        s.h_min = sigma_[i];
        s.h_argmin = i;
      }
      s.tip_clearance = std::min(s.tip_clearance, sigma_distance_lower_bound(sigma_[i], env_[i].exponent, smin_[i]));
    }
    s.h_min_between = s.h_min;
    for (int i = 0; i < nse; ++i) enters(i, s.p, sigma_[i], s);
    if (!prev) return;
    double reach = 0.0;  // max distance of the resampled points from s.p
    for (int j = 1; j < substeps_; ++j) {
      const double u = static_cast<double>(j) / substeps_;
      const double h00 = 2 * u * u * u - 3 * u * u + 1, h10 = u * u * u - 2 * u * u + u;
      const double h01 = -2 * u * u * u + 3 * u * u, h11 = u * u * u - u * u;
      between_[j] = h00 * prev->p + h10 * dt * prev->v + h01 * s.p + h11 * dt * s.v;
      reach = std::max(reach, (between_[j] - s.p).norm());
    }
    // Only super-ellipsoids that could go below max(h_min, 0) on these points need them
    // evaluated: the gauge l^(1/2n) is 1/s_min-Lipschitz (barrier.hpp), so every point within
    // `reach` has gauge >= gauge(s.p) - reach / s_min; when that bound (less a rounding
    // allowance) exceeds the gauge of level max(h_min, 0) + 1, sigma_i stays above h_min and 0
    // there: it changes neither h_min_between nor the verdict (the same result as evaluating
    // all of them).
    for (int i = 0; i < nse; ++i) {
      const double e = 1.0 / (2.0 * env_[i].exponent);
      const double lower = std::pow(sigma_[i] + 1.0, e) - reach / smin_[i];
      if (lower > std::pow(std::max(s.h_min + 1.0, 1.0), e) * (1.0 + 1e-9) + 1e-12) continue;
      for (int j = 1; j < substeps_; ++j) {
        const double sig = env_[i].sigma(between_[j]);
        s.h_min_between = std::min(s.h_min_between, sig);
        enters(i, between_[j], sig, s);
      }
    }
  }

 private:
  void enters(int i, const Eigen::Vector3d& p, double sig, FilterSample& s) const {
    if (sig < 0.0 && sig < -sigma_tolerance(env_[i], p) && (!s.enters || sig < s.enter_depth)) {
      s.enters = true;
      s.enter_depth = sig;
      s.enter_superellipsoid = i;
    }
  }
  const std::vector<SuperEllipsoid>& env_;
  std::vector<double> smin_, sigma_;
  std::vector<Eigen::Vector3d> between_;
  int substeps_;
};

// The verdict's per-sample work: the tip's figures (TipCheck) and, on the Franka, the whole-body
// check (BodyVerifier), on the samples the loop has written, in their order. Nothing in it feeds
// the control (the QP's rows are built from the state, never from these figures), so with
// FilterOptions::verify_thread it runs on a second thread beside the loop: the loop says how
// many samples are written every kBatch periods and at its end (one lock per batch, not per
// period), the verifier works through them and finish() waits for it. Each sample's figures
// depend only on that sample, its predecessor and the running per-capsule minima, taken in the
// same order, so inline and threaded runs give the same bits (tested). The samples live in
// res.samples, reserved for the whole run before the loop: the loop's push_backs never move
// them, and the two threads touch different members of a sample (the loop reads p, v and tau of
// the last one; the verifier writes only the figures).
class SampleVerifier {
 public:
  static constexpr long kBatch = 64;
  // body: the whole-body check (nullptr: none). res.samples must be reserved for the whole run.
  SampleVerifier(const std::vector<SuperEllipsoid>& envelope, std::unique_ptr<BodyVerifier> body,
                 const FilterOptions& opt, double dt, FilterResult& res)
      : tip_(envelope, opt.check_substeps), body_(std::move(body)), dt_(dt), res_(res), base_(res.samples.data()) {
    if (opt.verify_thread) thread_ = std::thread([this] { run(); });
  }
  SampleVerifier(const SampleVerifier&) = delete;
  SampleVerifier& operator=(const SampleVerifier&) = delete;
  ~SampleVerifier() {  // a loop that threw: stop without finishing
    if (!thread_.joinable()) return;
    {
      std::lock_guard<std::mutex> l(m_);
      abort_ = true;
    }
    cv_.notify_one();
    thread_.join();
  }
  // The loop's side, after it pushed sample n - 1.
  void written(long n) {
    if (!thread_.joinable()) {
      const double c0 = thread_cpu_seconds();
      for (; next_ < n; ++next_) verify(next_);
      res_.verify_cpu_seconds += thread_cpu_seconds() - c0;
      return;
    }
    if (n % kBatch != 0) return;
    publish(n, false);
  }
  // Every sample written (n of them): waits for the verifier, rethrows what it threw.
  void finish(long n) {
    if (thread_.joinable()) {
      const auto w0 = std::chrono::steady_clock::now();
      publish(n, true);
      thread_.join();
      if (error_) std::rethrow_exception(error_);
      if (body_) body_->finish(res_);
      res_.verify_wait_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
      res_.verify_cpu_seconds = worker_cpu_;
    } else {
      written(n);
      if (body_) body_->finish(res_);
    }
  }

 private:
  void publish(long n, bool done) {
    {
      std::lock_guard<std::mutex> l(m_);
      available_ = n;
      done_ = done;
    }
    cv_.notify_one();
  }
  void verify(long k) {
    FilterSample& s = base_[k];
    tip_.run(k > 0 ? &base_[k - 1] : nullptr, dt_, s);
    if (body_) body_->check(k > 0 ? &base_[k - 1] : nullptr, dt_, s, res_);
  }
  void run() {
    const double c0 = thread_cpu_seconds();
    try {
      for (;;) {
        long n = 0;
        bool done = false;
        {
          std::unique_lock<std::mutex> l(m_);
          cv_.wait(l, [&] { return abort_ || done_ || available_ > next_; });
          if (abort_) break;
          n = available_;
          done = done_;
        }
        for (; next_ < n; ++next_) verify(next_);
        if (done) break;
      }
    } catch (...) {
      error_ = std::current_exception();
    }
    worker_cpu_ = thread_cpu_seconds() - c0;
  }

  TipCheck tip_;
  std::unique_ptr<BodyVerifier> body_;
  double dt_;
  FilterResult& res_;
  FilterSample* base_;
  long next_ = 0;  // the next sample to verify (the verifier's own)
  std::thread thread_;
  std::mutex m_;
  std::condition_variable cv_;
  long available_ = 0;
  bool done_ = false, abort_ = false;
  std::exception_ptr error_;
  double worker_cpu_ = 0.0;
};

}  // namespace fg

// Private to libsafety: the verdict's per-sample figures of a filter run (filter.hpp), apart
// from the control: the tip's (TipCheck), the whole body's (BodyVerifier), and the thread that
// computes them beside the control loop (SampleVerifier).
#pragma once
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
class BodyVerifier {
 public:
  BodyVerifier(const std::vector<SuperEllipsoid>& envelope, const FrankaModel& model, const FilterOptions& opt,
               double clearance);
  // Whole-body figures of the sample's state into s (h_body_min, ...); also updates res's
  // per-capsule minima and counts (samples taken in order).
  void check(FilterSample& s, FilterResult& res);

 private:
  FrankaModel model_;  // chain deep-copied
  WholeBodyRows wb_;
  FrankaFrames frames_;
};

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
      res_.verify_wait_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
      res_.verify_cpu_seconds = worker_cpu_;
      if (error_) std::rethrow_exception(error_);
    } else {
      written(n);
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
    if (body_) body_->check(s, res_);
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

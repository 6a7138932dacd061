#include "safety/filter.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "formats/error.hpp"
#include "formats/io.hpp"
#include "filter_franka.hpp"
#define FG_HAVE_FRANKA 1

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

GuidanceMode parse_guidance_mode(const std::string& s) {
  if (s == "plan") return GuidanceMode::plan;
  if (s == "paper") return GuidanceMode::paper;
  throw std::invalid_argument("unknown guidance '" + s + "' (expected plan or paper)");
}

namespace {

std::string vec_str(const Eigen::Vector3d& p) {
  return "[" + format_double(p.x()) + ", " + format_double(p.y()) + ", " + format_double(p.z()) + "]";
}

void check_reference(const std::vector<SuperEllipsoid>& env, const std::vector<SuperEllipsoid>& barrier_sets,
                     const Reference& ref, const std::string& name, const FilterOptions& opt, double clearance) {
  const std::size_t n = ref.t.size();
  if (ref.x.size() != n || ref.y.size() != n || ref.z.size() != n ||
      (ref.has_velocity && (ref.vx.size() != n || ref.vy.size() != n || ref.vz.size() != n)))
    throw InputError(name + ": columns have different lengths");
  if (n < 2) throw InputError(name + ": need at least 2 rows, got " + std::to_string(n));
  for (std::size_t i = 0; i < n; ++i) {
    auto row = [&] { return name + ": row " + std::to_string(i + 1) + ": "; };  // only on error
    bool finite = std::isfinite(ref.t[i]) && std::isfinite(ref.x[i]) && std::isfinite(ref.y[i]) &&
                  std::isfinite(ref.z[i]);
    if (ref.has_velocity)
      finite = finite && std::isfinite(ref.vx[i]) && std::isfinite(ref.vy[i]) && std::isfinite(ref.vz[i]);
    if (!finite) throw InputError(row() + "value is not finite");
    if (i > 0) {
      const double dt = ref.t[i] - ref.t[i - 1];
      if (!(dt > 0.0))
        throw InputError(row() + "t not strictly increasing (" + format_double(ref.t[i]) + " after " +
                         format_double(ref.t[i - 1]) + ")");
      const Eigen::Vector3d d(ref.x[i] - ref.x[i - 1], ref.y[i] - ref.y[i - 1], ref.z[i] - ref.z[i - 1]);
      const double speed = d.norm() / dt;
      if (speed > opt.max_speed)
        throw InputError(row() + "jump the robot cannot follow: " + format_double(speed) +
                         " m/s since the previous row, above the " + format_double(opt.max_speed) +
                         " m/s Cartesian limit");
    }
    if (ref.has_velocity) {
      const double s = Eigen::Vector3d(ref.vx[i], ref.vy[i], ref.vz[i]).norm();
      if (s > opt.max_speed)
        throw InputError(row() + "velocity " + format_double(s) + " m/s above the " +
                         format_double(opt.max_speed) + " m/s Cartesian limit");
    }
  }
  const Eigen::Vector3d p0(ref.x[0], ref.y[0], ref.z[0]);
  for (std::size_t i = 0; i < env.size(); ++i) {
    const double s = env[i].sigma(p0);
    if (s < -sigma_tolerance(env[i], p0))  // on the surface within rounding is outside (filter.hpp)
      throw InputError(name + ": row 1: start point " + vec_str(p0) + " inside superellipsoids[" +
                       std::to_string(i) + "] (sigma = " + format_double(s) + ")");
    const double sc = barrier_sets[i].sigma(p0);
    if (sc < -sigma_tolerance(barrier_sets[i], p0))
      throw InputError(name + ": row 1: start point " + vec_str(p0) + " within the clearance " +
                       format_double(clearance) + " m of superellipsoids[" + std::to_string(i) + "]");
  }
}

struct Resampler {
  const Reference& ref;
  std::vector<Eigen::Vector3d> vel;  // per reference row
  std::size_t seg = 0;
  explicit Resampler(const Reference& r) : ref(r), vel(r.t.size()) {
    const std::size_t n = r.t.size();
    auto P = [&](std::size_t i) { return Eigen::Vector3d(r.x[i], r.y[i], r.z[i]); };
    for (std::size_t i = 0; i < n; ++i) {
      if (r.has_velocity) {
        vel[i] = Eigen::Vector3d(r.vx[i], r.vy[i], r.vz[i]);
      } else {
        const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 == n ? i : i + 1;
        vel[i] = (P(b) - P(a)) / (r.t[b] - r.t[a]);
      }
    }
  }
  void at(double t, Eigen::Vector3d& p, Eigen::Vector3d& v) {
    while (seg + 2 < ref.t.size() && ref.t[seg + 1] <= t) ++seg;
    const double t0 = ref.t[seg], t1 = ref.t[seg + 1];
    const double u = std::clamp((t - t0) / (t1 - t0), 0.0, 1.0);
    p = Eigen::Vector3d(ref.x[seg] + u * (ref.x[seg + 1] - ref.x[seg]),
                        ref.y[seg] + u * (ref.y[seg + 1] - ref.y[seg]),
                        ref.z[seg] + u * (ref.z[seg + 1] - ref.z[seg]));
    v = vel[seg] + u * (vel[seg + 1] - vel[seg]);
  }
};

void record_margins(const FrankaRobot& fr, long k, double t, FilterResult& res) {
  const FrankaLimitMargins mg = fr.margins();
  if (!res.has_joint_limits || mg.position < res.position_margin) {
    res.position_margin = mg.position;
    res.position_joint = mg.position_joint;
    res.position_t = t;
  }
  if (!res.has_joint_limits || mg.velocity < res.velocity_margin) {
    res.velocity_margin = mg.velocity;
    res.velocity_joint = mg.velocity_joint;
    res.velocity_t = t;
  }
  if (k > 0 && (res.torque_t == 0.0 || mg.torque < res.torque_margin)) {  // tau after a step
    res.torque_margin = mg.torque;
    res.torque_joint = mg.torque_joint;
    res.torque_t = t;
  }
  res.has_joint_limits = true;
  res.clamped_steps = fr.clamped_steps();
}

void fill_franka_result(const FrankaRobot& fr, const FrankaFilterSide& side, FilterResult& res) {
  const FrankaModel& m = fr.model();
  res.q_min = m.q_min;
  res.q_max = m.q_max;
  res.dq_max = m.dq_max;
  res.ddq_max = m.ddq_max;
  res.jerk_max = franka_jerk_max();
  res.tau_max = m.tau_max;
  res.taudot_max = franka_taudot_max();
  res.tau_before = side.tau_before();
  res.gain_ramp_time = fr.options().gain_ramp_time;
  if (side.whole_body())
    for (const auto& c : side.whole_body()->capsules()) res.body_names.push_back(c.name);
}

void check_filter_options(const std::vector<SuperEllipsoid>& envelope, const FilterOptions& opt) {
  if (!(opt.rate > 0.0) || !std::isfinite(opt.rate))
    throw std::invalid_argument("run_filter: rate must be > 0");
  if (!(opt.force_limit > 0.0)) throw std::invalid_argument("run_filter: force limit must be > 0");
  if (!(opt.barrier.alpha1 > 0.0) || !(opt.barrier.alpha2 > 0.0))
    throw std::invalid_argument("run_filter: alpha1 and alpha2 must be > 0");
  if (!(opt.speed_limit >= 0.0) || !(opt.speed_gain > 0.0))
    throw std::invalid_argument("run_filter: speed limit must be >= 0 and its gain > 0");
  if (!(opt.margin_gain >= 0.0) || !(opt.margin_floor >= 0.0) || opt.check_substeps < 1 ||
      !(opt.slack_penalty > 0.0))
    throw std::invalid_argument("run_filter: margin gain/floor >= 0, check substeps >= 1, slack penalty > 0");
  if (envelope.empty()) throw std::invalid_argument("run_filter: empty envelope");
}

void record_infeasible(double t, const std::string& reason, FilterSample& s, FilterResult& res) {
  s.infeasible = true;
  if (res.infeasible_steps == 0) res.first_infeasible_t = t;
  ++res.infeasible_steps;
  if (res.infeasible_reasons.size() < 10) res.infeasible_reasons.push_back("t = " + format_double(t) + ": " + reason);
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

// CPU time of the calling thread (s): what the control loop costs on a core of its own, apart
// from preemption by other processes (the wall-clock step times include it).
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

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
  SampleVerifier(const std::vector<SuperEllipsoid>& envelope, const FrankaRobot* franka, double clearance,
                 const FilterOptions& opt, double dt, FilterResult& res)
      : tip_(envelope, opt.check_substeps), dt_(dt), res_(res), base_(res.samples.data()) {
    if (franka && opt.whole_body.enabled)
      body_ = std::make_unique<BodyVerifier>(envelope, franka->model(), opt, clearance);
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

// The force QP of eq. 21 (filter.hpp): rows 0..nb-1 barriers (then the speed row), then the
// force box; the relaxed QP when infeasible. For robots other than the Franka.
class ForceQp {
 public:
  ForceQp(int nse, const FilterOptions& opt)
      : nse_(nse), nb_(nse + (opt.speed_limit > 0.0 ? 1 : 0)), A_(nb_ + 6, 3), Ar_(nb_ + 7, 4), b_(nb_ + 6),
        br_(nb_ + 7), f_(3), fr_(4), Hr_(Eigen::MatrixXd::Identity(4, 4)), ws_(3, nb_ + 6), wsr_(4, nb_ + 7),
        rows_(nse), prev_psi2_(nse, 0.0) {
    A_.setZero();
    Ar_.setZero();
    for (int j = 0; j < 3; ++j) {
      A_(nb_ + j, j) = 1.0;
      A_(nb_ + 3 + j, j) = -1.0;
      b_[nb_ + j] = b_[nb_ + 3 + j] = -opt.force_limit;
      Ar_(nb_ + 1 + j, j) = 1.0;
      Ar_(nb_ + 4 + j, j) = -1.0;
      br_[nb_ + 1 + j] = br_[nb_ + 4 + j] = -opt.force_limit;
    }
    for (int i = 0; i < nb_; ++i) Ar_(i, 3) = 1.0;  // slack on every barrier row
    Ar_(nb_, 3) = 1.0;                               // s >= 0
    br_[nb_] = 0.0;
    Hr_(3, 3) = opt.slack_penalty;
    qo_.identity_hessian = true;
  }
  Eigen::Vector3d solve(const TipState& tip, const Eigen::Vector3d& Fn, const std::vector<SuperEllipsoid>& bset,
                        const FilterOptions& opt, double t, FilterSample& s, FilterResult& res);

 private:
  int nse_, nb_;
  Eigen::MatrixXd A_, Ar_;
  Eigen::VectorXd b_, br_, f_, fr_;
  Eigen::MatrixXd Hr_;
  QpWorkspace ws_, wsr_;
  QpResult qr_, qrr_;
  QpOptions qo_;
  std::vector<BarrierRow> rows_;
  std::vector<double> prev_psi2_;
  Eigen::Vector3d prev_F_ = Eigen::Vector3d::Zero();
  bool have_prev_ = false;
};

Eigen::Vector3d ForceQp::solve(const TipState& tip, const Eigen::Vector3d& Fn, const std::vector<SuperEllipsoid>& bset,
                               const FilterOptions& opt, double t, FilterSample& s, FilterResult& res) {
  if (nb_ > nse_) {
    // h_v = vmax^2 - |v|^2 (relative degree 1): -2 v.(drift + B F) >= -gamma h_v.
    const Eigen::Vector3d a = -2.0 * (tip.B.transpose() * tip.velocity);
    const double rhs = -opt.speed_gain * (opt.speed_limit * opt.speed_limit - tip.velocity.squaredNorm()) +
                       2.0 * tip.velocity.dot(tip.drift);
    const double na = a.norm();
    A_.row(nse_) = na > 1e-300 ? Eigen::RowVector3d(a.transpose() / na) : Eigen::RowVector3d::Zero();
    b_[nse_] = na > 1e-300 ? rhs / na : (rhs > 0.0 ? 1.0 : -1.0);
  }
  for (int i = 0; i < nse_; ++i) {
    rows_[i] = barrier_row(bset[i], tip, 0.0, opt.barrier);
    double margin = opt.margin_floor;
    if (have_prev_) margin += opt.margin_gain * std::abs(rows_[i].psi2_free + rows_[i].a.dot(prev_F_) - prev_psi2_[i]);
    rows_[i].rhs += margin;
    // Unit-norm rows (in N): tolerances and the relaxed slack get the units of force.
    const double na = rows_[i].a.norm();
    const double sc = na > 1e-300 ? 1.0 / na : 0.0;
    A_.row(i) = sc * rows_[i].a.transpose();
    b_[i] = na > 1e-300 ? sc * rows_[i].rhs : (rows_[i].rhs > 0.0 ? 1.0 : -1.0);
  }
  f_ = -Fn;
  const auto c0 = std::chrono::steady_clock::now();
  solve_qp(Eigen::MatrixXd(), f_, A_, b_, ws_, qr_, qo_);
  const bool ok = qr_.status == QpStatus::optimal;
  if (!ok) {
    if (qr_.status == QpStatus::max_iterations) ++res.qp_max_iterations;
    for (int i = 0; i < nb_; ++i) {
      Ar_.block<1, 3>(i, 0) = A_.row(i);
      br_[i] = b_[i];
    }
    fr_ << -Fn, 0.0;
    solve_qp(Hr_, fr_, Ar_, br_, wsr_, qrr_);
  }
  res.qp_seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count());
  ++res.qp_solves;
  const Eigen::Vector3d F = ok ? Eigen::Vector3d(qr_.x) : Eigen::Vector3d(qrr_.x.head<3>());
  if (!ok) {
    std::ostringstream os;
    os << to_string(qr_.status) << "; conflicting rows:";
    for (int i = 0; i < nb_ + 6; ++i)
      if (qr_.status == QpStatus::infeasible && qr_.farkas[i] > 0.0)
        os << (i < nse_  ? " barrier[" + std::to_string(i) + "]"
               : i < nb_ ? std::string(" speed-limit")
                         : " force-limit[" + std::to_string(i - nb_) + "]");
    os << "; relaxed QP " << to_string(qrr_.status) << ", slack " << format_double(qrr_.x[3]);
    record_infeasible(t, os.str(), s, res);
  }
  for (int i = 0; i < nse_; ++i) prev_psi2_[i] = rows_[i].psi2_free + rows_[i].a.dot(F);
  prev_F_ = F;
  have_prev_ = true;
  return F;
}

// F'_no of eq. 20 plus the guidance of eqs. 15-19 (fg-hocbf), the latter through the Franka's
// slew limit (FilterOptions::guide_slew); guide_applied carries it between steps.
// The plan's state between steps: its clock (guidance_plan.hpp 4).
struct PlanState {
  std::size_t cursor = 0;
  double te = -std::numeric_limits<double>::infinity();
};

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

// The planner's inputs (guidance_plan.hpp): the reference on its grid, the tip (grown by the
// clearance) and, on the Franka with the whole body on, the capsules rigid with the tool (frames 7
// and 8: the orientation is held at its target) relative to the tip at the start pose.
GuidancePlan make_plan(const std::vector<SuperEllipsoid>& envelope, const Reference& ref, const FrankaRobot* franka,
                       double clearance, const FilterOptions& opt) {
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
  if (franka && opt.whole_body.enabled) {
    FrankaFrames fr;
    const JointVector q = franka->q();
    franka_frames(franka->model(), Vector7d(q.head<7>()), fr);
    const Eigen::Vector3d tip = franka->tip().position;
    for (const BodyCapsule& c : franka_body_capsules(opt.whole_body.tool_length, opt.whole_body.tool_radius)) {
      if (c.frame < 7) continue;  // links 4-6 move relative to the tool
      PlanBody b;
      b.a = fr.point(c.frame, c.a) - tip;
      b.b = fr.point(c.frame, c.b) - tip;
      b.radius = c.radius;
      bodies.push_back(b);
    }
  }
  return GuidancePlan(envelope, times, pos, bodies, opt.plan);
}

// The number of control periods of the run (the reference's span at opt.rate), within the
// run's memory bound (about 300 bytes a sample), checked before the cast to an integer.
long period_count(const Reference& ref, const FilterOptions& opt, const std::string& name) {
  const double t0 = ref.t.front();
  const double span = (ref.t.back() - t0) * opt.rate;
  if (!(span <= double(kMaxFilterSamples)))
    throw InputError(name + ": the reference spans " + format_double(ref.t.back() - t0) + " s, " +
                     format_double(std::floor(span)) + " samples at " + format_double(opt.rate) +
                     " Hz: more than the limit of " + std::to_string(kMaxFilterSamples));
  return static_cast<long>(std::floor(span + 1e-9));
}

// After the loop: the guidance events or planned detours, and the whole-body rows' late starts.
void record_guidance_and_rows(const ForceGuidance& guidance, const GuidancePlan* plan, const FrankaFilterSide* side,
                              FilterResult& res) {
  res.events = guidance.events();
  if (plan) {
    res.detours = plan->detours();
    res.plan_residual = plan->residual_conflicts();
  }
  if (side && side->whole_body()) {
    res.late_rows = side->whole_body()->late_rows();
    res.first_late = side->whole_body()->first_late();
  }
}

// Applies the period's command (the Franka's torque, else the point robot's force) and returns
// the simulated plant's share of its wall time (s): the Franka's integration, the point robot's
// whole step.
double step_plant(Robot& robot, FrankaRobot* franka, const Vector7d& torque, const Eigen::Vector3d& F, double dt) {
  if (franka) {
    franka->apply_torque(torque, dt);
    return franka->last_integrate_seconds();
  }
  const auto p0 = std::chrono::steady_clock::now();
  robot.step(F, dt);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - p0).count();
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

FilterResult run_filter(const std::vector<SuperEllipsoid>& envelope, const Reference& ref,
                        const std::string& name, Robot& robot, const FilterOptions& opt) {
  check_filter_options(envelope, opt);
  FrankaRobot* franka = dynamic_cast<FrankaRobot*>(&robot);
  const double clearance = opt.clearance >= 0.0 ? opt.clearance : franka ? opt.whole_body.tool_radius : 0.0;
  std::vector<SuperEllipsoid> bset;
  for (const auto& se : envelope) bset.push_back(offset_superellipsoid(se, clearance));
  check_reference(envelope, bset, ref, name, opt, clearance);
  if (franka) check_reference_reachable(franka->model(), ref, name);

  FilterResult res;
  res.robot = robot.name();
  res.clearance = clearance;
  res.goal = Eigen::Vector3d(ref.x.back(), ref.y.back(), ref.z.back());
  robot.reset(Eigen::Vector3d(ref.x[0], ref.y[0], ref.z[0]));
  std::unique_ptr<FrankaFilterSide> side;
  if (franka) {
    side = std::make_unique<FrankaFilterSide>(envelope, bset, *franka, opt, clearance, name);
    fill_franka_result(*franka, *side, res);
  }
  Resampler rs(ref);
  const double dt = 1.0 / opt.rate, t0 = ref.t.front();
  const long K = period_count(ref, opt, name);
  const bool use_qp = opt.method != FilterMethod::apf;
  reserve_loop_buffers(K, use_qp, res);
  ForceGuidance guidance(envelope, opt.guidance);
  std::unique_ptr<GuidancePlan> plan;
  PlanState plan_state;
  if (opt.method == FilterMethod::fg_hocbf && opt.guidance_mode == GuidanceMode::plan)
    plan = std::make_unique<GuidancePlan>(make_plan(envelope, ref, franka, clearance, opt));
  ForceQp force_qp(static_cast<int>(bset.size()), opt);
  Eigen::Vector3d guide_applied = Eigen::Vector3d::Zero();

  const double cpu0 = thread_cpu_seconds();
  const auto wall0 = std::chrono::steady_clock::now();
  SampleVerifier verifier(envelope, franka, clearance, opt, dt, res);  // after the reserve: res.samples stays put
  for (long k = 0; k <= K; ++k) {
    const auto step0 = std::chrono::steady_clock::now();
    const double t = t0 + static_cast<double>(k) * dt;
    FilterSample s;
    s.t = t;
    rs.at(t, s.p_ref, s.v_ref);
    const TipState& tip = robot.tip();
    s.p = tip.position;
    s.v = tip.velocity;
    if (franka) {
      side->begin_step();
      record_margins(*franka, k, t, res);
    }
    s.q = robot.q();
    s.dq = robot.dq();
    s.tau = robot.tau();
    if (k == K && k > 0 && franka) s.tau = res.samples.back().tau;  // repeats the last period's torque
    if (k == K) {
      res.samples.push_back(std::move(s));
      break;
    }

    const Eigen::Vector3d Fno = nominal_force(s.p_ref, s.v_ref, s.p, s.v, opt.nominal);  // eq. 20
    const Eigen::Vector3d Fn = guided_nominal(s, Fno, guidance, plan.get(), plan_state, tip.B, franka != nullptr, dt, opt,
                                             guide_applied);
    s.nominal = Fn;
    Eigen::Vector3d F = Fn;  // on the Franka's torque QP: the nominal (no tip force of its own)
    Vector7d torque = Vector7d::Zero();
    if (side && use_qp) {  // the torque QP (filter_franka.hpp)
      const auto c0 = std::chrono::steady_clock::now();
      const FrankaStep st = side->solve(Fn, opt, dt);
      res.qp_seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count());
      ++res.qp_solves;
      if (st.status == QpStatus::max_iterations) ++res.qp_max_iterations;
      torque = st.tau;
      if (st.infeasible) record_infeasible(t, st.reason, s, res);
    } else if (!use_qp) {  // apf (on the Franka through its controller; no limit rows)
      F = (Fno + apf_repulsion(envelope, s.p, opt.apf)).cwiseMax(-opt.force_limit).cwiseMin(opt.force_limit);
      if (franka) torque = franka->command(F);
    } else {
      F = force_qp.solve(tip, Fn, bset, opt, t, s, res);
    }
    s.force = F;
    if (franka) s.tau = torque.cwiseMax(-franka->model().tau_max).cwiseMin(franka->model().tau_max);
    res.samples.push_back(std::move(s));
    verifier.written(static_cast<long>(res.samples.size()));
    const double plant = step_plant(robot, franka, torque, F, dt);
    res.step_seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - step0).count());
    res.control_seconds.push_back(res.step_seconds.back() - plant);
    if (opt.progress && (k % 1000 == 0)) opt.progress(static_cast<double>(k) / static_cast<double>(K));
  }
  verifier.finish(static_cast<long>(res.samples.size()));
  res.run_wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  res.loop_cpu_seconds = thread_cpu_seconds() - cpu0;
  record_guidance_and_rows(guidance, plan.get(), side.get(), res);
  if (opt.progress) opt.progress(1.0);
  return res;
}

Table filter_table(const FilterResult& r) {
  Table t;
  t.columns = {"t", "x", "y", "z", "vx", "vy", "vz", "xr", "yr", "zr", "h_min"};
  const std::size_t nj = r.samples.empty() ? 0 : static_cast<std::size_t>(r.samples.front().q.size());
  for (const char* pre : {"q", "dq", "tau"})
    for (std::size_t j = 0; j < nj; ++j) t.columns.push_back(pre + std::to_string(j + 1));
  const bool body = !r.body_names.empty();
  if (body) {
    t.columns.push_back("h_body_min");
    t.columns.push_back("body");
  }
  t.rows.reserve(r.samples.size());
  for (const auto& s : r.samples) {
    std::vector<double> row = {s.t,     s.p.x(),     s.p.y(),     s.p.z(),     s.v.x(), s.v.y(),
                               s.v.z(), s.p_ref.x(), s.p_ref.y(), s.p_ref.z(), s.h_min};
    for (const JointVector* v : {&s.q, &s.dq, &s.tau})
      for (std::size_t j = 0; j < nj; ++j)
        row.push_back(j < static_cast<std::size_t>(v->size()) ? (*v)[j] : 0.0);
    if (body) {
      row.push_back(s.h_body_min);
      row.push_back(static_cast<double>(s.body_argmin));
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

}  // namespace fg

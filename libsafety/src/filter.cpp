#include "safety/filter.hpp"

#include <algorithm>
#include <chrono>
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

}  // namespace

FilterResult run_filter(const std::vector<SuperEllipsoid>& envelope, const Reference& ref,
                        const std::string& name, Robot& robot, const FilterOptions& opt) {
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
  const double dt = 1.0 / opt.rate;
  const double t0 = ref.t.front();
  const long K = static_cast<long>(std::floor((ref.t.back() - t0) * opt.rate + 1e-9));
  res.samples.reserve(K + 1);
  res.step_seconds.reserve(K);
  if (opt.method != FilterMethod::apf) res.qp_seconds.reserve(K);

  const int nse = static_cast<int>(bset.size());
  const bool speed_row = opt.speed_limit > 0.0;
  const int nb = nse + (speed_row ? 1 : 0);  // barrier rows, then the speed row
  const bool use_qp = opt.method != FilterMethod::apf;
  ForceGuidance guidance(envelope, opt.guidance);
  // QP of eq. 21: rows 0..nb-1 barriers, then the force box.
  Eigen::MatrixXd A(nb + 6, 3), Ar(nb + 7, 4);
  Eigen::VectorXd b(nb + 6), br(nb + 7), f(3), fr(4);
  A.setZero();
  Ar.setZero();
  for (int j = 0; j < 3; ++j) {
    A(nb + j, j) = 1.0;
    A(nb + 3 + j, j) = -1.0;
    b[nb + j] = b[nb + 3 + j] = -opt.force_limit;
    Ar(nb + 1 + j, j) = 1.0;
    Ar(nb + 4 + j, j) = -1.0;
    br[nb + 1 + j] = br[nb + 4 + j] = -opt.force_limit;
  }
  for (int i = 0; i < nb; ++i) Ar(i, 3) = 1.0;  // slack on every barrier row
  Ar(nb, 3) = 1.0;                              // s >= 0
  br[nb] = 0.0;
  Eigen::MatrixXd Hr = Eigen::MatrixXd::Identity(4, 4);
  Hr(3, 3) = opt.slack_penalty;
  QpWorkspace ws(3, nb + 6), wsr(4, nb + 7);
  QpResult qr, qrr;
  QpOptions qo;
  qo.identity_hessian = true;
  std::vector<BarrierRow> rows(nse);
  std::vector<double> sample_sigma(nse), envelope_smin(nse);
  for (int i = 0; i < nse; ++i) envelope_smin[i] = envelope[i].semi_axes.minCoeff();
  std::vector<Eigen::Vector3d> between(opt.check_substeps);
  std::vector<double> prev_psi2(nse, 0.0);
  Eigen::Vector3d prev_F = Eigen::Vector3d::Zero();
  Eigen::Vector3d guide_applied = Eigen::Vector3d::Zero();
  bool have_prev = false;

  for (long k = 0; k <= K; ++k) {
    const auto step0 = std::chrono::steady_clock::now();
    const double t = t0 + static_cast<double>(k) * dt;
    FilterSample s;
    s.t = t;
    rs.at(t, s.p_ref, s.v_ref);
    const TipState& tip = robot.tip();
    s.p = tip.position;
    s.v = tip.velocity;
    s.h_min = std::numeric_limits<double>::infinity();
    for (int i = 0; i < nse; ++i) {
      sample_sigma[i] = envelope[i].sigma(s.p);
      if (sample_sigma[i] < s.h_min) {
        s.h_min = sample_sigma[i];
        s.h_argmin = i;
      }
    }
    s.h_min_between = s.h_min;
    auto check_enters = [&s](const SuperEllipsoid& se, int i, const Eigen::Vector3d& p, double sig) {
      if (sig < 0.0 && sig < -sigma_tolerance(se, p) && (!s.enters || sig < s.enter_depth)) {
        s.enters = true;
        s.enter_depth = sig;
        s.enter_superellipsoid = i;
      }
    };
    for (int i = 0; i < nse; ++i) check_enters(envelope[i], i, s.p, sample_sigma[i]);
    if (k > 0) {
      const FilterSample& pr = res.samples.back();
      double reach = 0.0;  // max distance of the resampled points from s.p
      for (int j = 1; j < opt.check_substeps; ++j) {
        const double u = static_cast<double>(j) / opt.check_substeps;
        const double h00 = 2 * u * u * u - 3 * u * u + 1, h10 = u * u * u - 2 * u * u + u;
        const double h01 = -2 * u * u * u + 3 * u * u, h11 = u * u * u - u * u;
        between[j] = h00 * pr.p + h10 * dt * pr.v + h01 * s.p + h11 * dt * s.v;
        reach = std::max(reach, (between[j] - s.p).norm());
      }
      // Only super-ellipsoids that could go below max(h_min, 0) on these points need them
      // evaluated: the gauge l^(1/2n) is 1/s_min-Lipschitz (barrier.hpp), so every point within
      // `reach` has gauge >= gauge(s.p) - reach / s_min; when that bound (less a rounding
      // allowance) exceeds the gauge of level max(h_min, 0) + 1, sigma_i stays above h_min and 0
      // there: it changes neither h_min_between nor the verdict (the same result as evaluating
      // all of them).
      for (int i = 0; i < nse; ++i) {
        const double e = 1.0 / (2.0 * envelope[i].exponent);
        const double lower = std::pow(sample_sigma[i] + 1.0, e) - reach / envelope_smin[i];
        if (lower > std::pow(std::max(s.h_min + 1.0, 1.0), e) * (1.0 + 1e-9) + 1e-12) continue;
        for (int j = 1; j < opt.check_substeps; ++j) {
          const double sig = envelope[i].sigma(between[j]);
          s.h_min_between = std::min(s.h_min_between, sig);
          check_enters(envelope[i], i, between[j], sig);
        }
      }
    }
    if (franka) {
      side->begin_step();
      side->check(s, res);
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
    Eigen::Vector3d Fn = Fno;
    if (opt.method == FilterMethod::fg_hocbf) {
      const Eigen::Vector3d G = guidance.update(t, s.p_ref, s.v_ref, s.p);
      if (franka && opt.guide_slew > 0.0) {  // ramp F_a / F_b on and off (filter.hpp guide_slew)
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
    }
    s.nominal = Fn;
    Eigen::Vector3d F;
    Vector7d torque = Vector7d::Zero();
    if (side && use_qp) {  // the torque QP (filter_franka.hpp)
      const auto c0 = std::chrono::steady_clock::now();
      const FrankaStep st = side->solve(Fn, opt, dt);
      res.qp_seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count());
      ++res.qp_solves;
      if (st.status == QpStatus::max_iterations) ++res.qp_max_iterations;
      torque = st.tau;
      F = Fn;  // the nominal: the torque QP has no tip force of its own
      if (st.infeasible) {
        s.infeasible = true;
        if (res.infeasible_steps == 0) res.first_infeasible_t = t;
        ++res.infeasible_steps;
        if (res.infeasible_reasons.size() < 10) res.infeasible_reasons.push_back("t = " + format_double(t) + ": " + st.reason);
      }
    } else if (side) {  // apf on the Franka: the force through the controller, limits unchecked by rows
      F = (Fno + apf_repulsion(envelope, s.p, opt.apf)).cwiseMax(-opt.force_limit).cwiseMin(opt.force_limit);
      torque = franka->command(F);
    } else if (!use_qp) {
      F = (Fno + apf_repulsion(envelope, s.p, opt.apf)).cwiseMax(-opt.force_limit).cwiseMin(opt.force_limit);
    } else {
      if (speed_row) {
        // h_v = vmax^2 - |v|^2 (relative degree 1): -2 v.(drift + B F) >= -gamma h_v.
        const Eigen::Vector3d a = -2.0 * (tip.B.transpose() * tip.velocity);
        const double rhs =
            -opt.speed_gain * (opt.speed_limit * opt.speed_limit - tip.velocity.squaredNorm()) +
            2.0 * tip.velocity.dot(tip.drift);
        const double na = a.norm();
        A.row(nse) = na > 1e-300 ? Eigen::RowVector3d(a.transpose() / na) : Eigen::RowVector3d::Zero();
        b[nse] = na > 1e-300 ? rhs / na : (rhs > 0.0 ? 1.0 : -1.0);
      }
      for (int i = 0; i < nse; ++i) {
        rows[i] = barrier_row(bset[i], tip, 0.0, opt.barrier);
        double margin = opt.margin_floor;
        if (have_prev)
          margin += opt.margin_gain * std::abs(rows[i].psi2_free + rows[i].a.dot(prev_F) - prev_psi2[i]);
        rows[i].rhs += margin;
        // Unit-norm rows (in N): tolerances and the relaxed slack get the units of force.
        const double na = rows[i].a.norm();
        const double sc = na > 1e-300 ? 1.0 / na : 0.0;
        A.row(i) = sc * rows[i].a.transpose();
        b[i] = na > 1e-300 ? sc * rows[i].rhs : (rows[i].rhs > 0.0 ? 1.0 : -1.0);
      }
      f = -Fn;
      const auto c0 = std::chrono::steady_clock::now();
      solve_qp(Eigen::MatrixXd(), f, A, b, ws, qr, qo);
      bool ok = qr.status == QpStatus::optimal;
      if (!ok) {
        if (qr.status == QpStatus::max_iterations) ++res.qp_max_iterations;
        for (int i = 0; i < nb; ++i) {
          Ar.block<1, 3>(i, 0) = A.row(i);
          br[i] = b[i];
        }
        fr << -Fn, 0.0;
        solve_qp(Hr, fr, Ar, br, wsr, qrr);
      }
      res.qp_seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count());
      ++res.qp_solves;
      if (ok) {
        F = qr.x;
      } else {
        F = qrr.x.head<3>();
        s.infeasible = true;
        if (res.infeasible_steps == 0) res.first_infeasible_t = t;
        ++res.infeasible_steps;
        if (res.infeasible_reasons.size() < 10) {
          std::ostringstream os;
          os << "t = " << format_double(t) << ": " << to_string(qr.status) << "; conflicting rows:";
          for (int i = 0; i < nb + 6; ++i)
            if (qr.status == QpStatus::infeasible && qr.farkas[i] > 0.0)
              os << (i < nse  ? " barrier[" + std::to_string(i) + "]"
                     : i < nb ? std::string(" speed-limit")
                              : " force-limit[" + std::to_string(i - nb) + "]");
          os << "; relaxed QP " << to_string(qrr.status) << ", slack " << format_double(qrr.x[3]);
          res.infeasible_reasons.push_back(os.str());
        }
      }
      for (int i = 0; i < nse; ++i) prev_psi2[i] = rows[i].psi2_free + rows[i].a.dot(F);
      prev_F = F;
      have_prev = true;
    }
    s.force = F;
    if (side) {
      s.tau = torque.cwiseMax(-franka->model().tau_max).cwiseMin(franka->model().tau_max);
      res.samples.push_back(std::move(s));
      franka->apply_torque(torque, dt);
    } else {
      res.samples.push_back(std::move(s));
      robot.step(F, dt);
    }
    res.step_seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - step0).count());
    if (opt.progress && (k % 1000 == 0)) opt.progress(static_cast<double>(k) / static_cast<double>(K));
  }
  res.events = guidance.events();
  if (side && side->whole_body()) {
    res.late_rows = side->whole_body()->late_rows();
    res.first_late = side->whole_body()->first_late();
  }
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

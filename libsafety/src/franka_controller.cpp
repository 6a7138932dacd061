#include "franka_controller.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <sstream>
#include <kdl/chain.hpp>

#include "formats/error.hpp"
#include "formats/io.hpp"
#include "safety/apf.hpp"
#include "safety/franka_ik.hpp"
#include "sample_verifier.hpp"

namespace fg {

void check_reference_reachable(const FrankaModel& model, const Reference& ref, const std::string& name,
                               const Eigen::Matrix3d& start_rotation) {
  const std::size_t n = ref.t.size();
  const std::size_t stride = std::max<std::size_t>(1, n / 400);
  FrankaIkOptions io;  // each point seeded from the last reachable one's solution (faster)
  io.rotation = start_rotation;  // zero: the q_ready orientation (solve_franka_ik's default)
  auto check = [&](std::size_t i) {
    const Eigen::Vector3d p(ref.x[i], ref.y[i], ref.z[i]);
    if (ref.has_axis)
      io.rotation = rotation_with_tool_axis(start_rotation, Eigen::Vector3d(ref.ax[i], ref.ay[i], ref.az[i]));
    const FrankaIkResult ik = solve_franka_ik(model, p, io);
    io.use_seed = true;
    io.seed = ik.q;
    if (ik.status != FrankaIkResult::Status::ok)
      throw InputError(name + ": row " + std::to_string(i + 1) + ": point [" + format_double(p.x()) + ", " +
                       format_double(p.y()) + ", " + format_double(p.z()) + "] m is out of the arm's reach (" +
                       (ik.status == FrankaIkResult::Status::joint_limits
                            ? "the IK solution at the row's tool orientation breaks a joint limit"
                            : "no IK solution at the row's tool orientation") +
                       ")");
  };
  for (std::size_t i = 0; i < n; i += stride) check(i);
  check(n - 1);
}

FrankaTorqueQp::FrankaTorqueQp(const std::vector<SuperEllipsoid>& envelope,
                                   const std::vector<SuperEllipsoid>& tip_sets, FrankaRobot& robot,
                                   const FilterOptions& opt, double clearance, const std::string& name)
    : robot_(robot),
      tip_sets_(tip_sets),
      barrier_rows_(0, opt.margin_floor, opt.margin_gain) {
  if (opt.whole_body.enabled) wb_ = std::make_unique<WholeBodyRows>(envelope, opt.whole_body, clearance);
  barrier_rows_ = BarrierRowBuilder<7>(static_cast<int>(tip_sets.size()) + (wb_ ? wb_->pairs() : 0), opt.margin_floor,
                                       opt.margin_gain);
  franka_frames(robot.model(), robot.state().q, frames_);
  tau_before_ = robot.state().g;  // at rest: the gravity-compensating torque
  tau_prev_ = tau_before_;
  if (wb_) {
    const BodyCheck c = wb_->check(frames_);
    if (c.inside)
      throw InputError(name + ": row 1: start pose has " + wb_->capsules()[c.inside_capsule].name +
                       " inside superellipsoids[" + std::to_string(c.inside_superellipsoid) +
                       "] grown by its radius and clearance " +
                       format_double(wb_->capsules()[c.inside_capsule].radius + wb_->clearance()) + " m (sigma " +
                       format_double(c.inside_sigma) + ")");
  }
  const std::size_t nse = tip_sets.size();
  const int m = static_cast<int>(nse) + 1 + (wb_ ? wb_->pairs() : 0) + 84;
  rows_.reserve(static_cast<std::size_t>(m));
  H_.setZero(7, 7);
  f_.setZero(7);
  Hr_.setZero(8, 8);
  Hr_(7, 7) = opt.slack_penalty;
  fr_.setZero(8);
  ws_.resize(7, m);
  wsr_.resize(8, m + 1);
}

void FrankaTorqueQp::begin_step() { franka_frames(robot_.model(), robot_.state().q, frames_); }

std::string FrankaTorqueQp::row_name(int r) const {
  const RowKind k = rows_.kind[r];
  const int i = rows_.index[r];
  if (k == RowKind::tip) return "barrier[" + std::to_string(i) + "]";
  if (k == RowKind::speed) return "speed-limit";
  if (k == RowKind::body && wb_)
    return wb_->capsules()[i / wb_->superellipsoids()].name + "/superellipsoids[" +
           std::to_string(i % wb_->superellipsoids()) + "]";
  return std::string(to_string(k)) + "[joint " + std::to_string(i + 1) + "]";
}

void FrankaTorqueQp::build_rows(const Eigen::Vector3d& v_tip, const FilterOptions& opt, double dt, bool barriers) {
  const FrankaState& st = robot_.state();
  rows_.clear();
  barrier_rows_.begin_step();
  JointAffineModel m;
  m.q = st.q;
  m.dq = st.dq;
  m.ddq0 = ddq0_;
  m.Bq = Minv_;
  m.Bt = Matrix7d::Identity();
  if (!barriers) {
    append_joint_limit_rows(robot_.model(), m, tau_prev_, ddq_prev_, dt, opt.joint_limits, rows_);
    return;
  }
  const Eigen::Matrix<double, 3, 7> Jp = st.J.topRows<3>();
  const Eigen::Vector3d drift = Jp * ddq0_ + st.dJdq.head<3>();  // tip acceleration at tau = 0
  const Eigen::Matrix<double, 3, 7> B = Jp * Minv_;
  TipState ts;  // acceleration form (drift 0, B = I)
  ts.position = st.tip_position;
  ts.velocity = v_tip;
  for (std::size_t i = 0; i < tip_sets_.size(); ++i) {  // eq. 21 per super-ellipsoid
    BarrierRow br = barrier_row(tip_sets_[i], ts, 0.0, opt.barrier);
    ConstraintRows::Row a;
    accel_row_to_decision(br, drift, B, a);
    rows_.add(a, barrier_rows_.rhs(static_cast<int>(i), br.psi2_free, a), RowKind::tip, static_cast<int>(i));
  }
  if (opt.speed_limit > 0.0) {  // h_v = vmax^2 - |v|^2: -2 v . pdd >= -gamma h_v
    const Eigen::Vector3d g = -2.0 * v_tip;
    rows_.add(B.transpose() * g,
              -opt.speed_gain * (opt.speed_limit * opt.speed_limit - v_tip.squaredNorm()) - g.dot(drift),
              RowKind::speed, 0);
  }
  if (wb_)
    wb_->append_rows(frames_, st.dq, ddq0_, Minv_, opt.barrier, barrier_rows_, static_cast<int>(tip_sets_.size()),
                     rows_);
  append_joint_limit_rows(robot_.model(), m, tau_prev_, ddq_prev_, dt, opt.joint_limits, rows_);
}

namespace {

// Whether a row of `kind` carries the slack at relaxation tier 1, 2 or 3 (franka_controller.hpp).
bool relaxable(RowKind kind, int tier) {
  switch (kind) {
    case RowKind::tip:
    case RowKind::speed:
    case RowKind::body:
      return true;
    case RowKind::q_lower:
    case RowKind::q_upper:
    case RowKind::dq:
      return tier >= 2;
    case RowKind::tau:
      return false;
    case RowKind::dtau:
    case RowKind::ddq:
    case RowKind::jerk:
      return tier >= 3;
  }
  return false;
}

const char* tier_name(int tier) {
  return tier == 1 ? "barrier and speed rows" : tier == 2 ? "barrier, speed, q and dq rows" : "every row but tau-max";
}

}  // namespace

FrankaStep FrankaTorqueQp::solve(const Vector7d& tau_nom, const FilterOptions& opt, double dt) {
  const FrankaState& st = robot_.state();
  Minv_ = robot_.mass_inverse();  // exactly symmetric
  ddq0_ = -Minv_ * robot_.plant_bias();
  build_rows(st.J.topRows<3>() * st.dq, opt, dt, true);
  const FrankaStep out = solve_rows(tau_nom);
  barrier_rows_.commit(out.tau);
  tau_prev_ = out.tau;
  ddq_prev_ = ddq0_ + Minv_ * out.tau;
  return out;
}

FrankaStep FrankaTorqueQp::solve_limits(const Vector7d& tau_nom, const FilterOptions& opt, double dt) {
  Minv_ = robot_.mass_inverse();
  ddq0_ = -Minv_ * robot_.plant_bias();
  build_rows(Eigen::Vector3d::Zero(), opt, dt, false);
  bool keeps = true;
  for (std::size_t r = 0; r < rows_.size() && keeps; ++r) keeps = rows_.a[r].dot(tau_nom) >= rows_.b[r];
  FrankaStep out;
  if (keeps)
    out.tau = tau_nom;
  else
    out = solve_rows(tau_nom);
  tau_prev_ = out.tau;
  ddq_prev_ = ddq0_ + Minv_ * out.tau;
  return out;
}

FrankaStep FrankaTorqueQp::solve_rows(const Vector7d& tau_nom) {
  // The QP holds this step's rows only (the QP workspaces keep the constructor's capacity), each
  // scaled to a unit row (N m): tolerances and slack in torque units.
  const int m = static_cast<int>(rows_.size());
  A_.resize(m, 7);
  b_.resize(m);
  for (int r = 0; r < m; ++r) {
    const double na = rows_.a[r].norm();
    if (na > 1e-300)
      A_.row(r) = rows_.a[r].transpose() / na;
    else
      A_.row(r).setZero();
    b_[r] = na > 1e-300 ? rows_.b[r] / na : (rows_.b[r] > 0.0 ? 1.0 : -1.0);
  }
  H_ = Minv_;
  f_ = -(Minv_ * tau_nom);
  solve_qp(H_, f_, A_, b_, ws_, qr_);
  FrankaStep out;
  out.status = qr_.status;
  if (qr_.status == QpStatus::optimal) {
    out.tau = qr_.x;
    return out;
  }
  out.infeasible = true;
  Hr_.topLeftCorner<7, 7>() = Minv_;
  fr_.head<7>() = f_;
  Ar_.setZero(m + 1, 8);
  br_.resize(m + 1);
  for (int tier = 1; tier <= 3; ++tier) {
    bool any = false;
    for (int r = 0; r < m; ++r) {  // slack on this tier's rows
      Ar_.block(r, 0, 1, 7) = A_.row(r);
      Ar_(r, 7) = relaxable(rows_.kind[r], tier) ? 1.0 : 0.0;
      any = any || Ar_(r, 7) != 0.0;
      br_[r] = b_[r];
    }
    Ar_(m, 7) = 1.0;  // s >= 0
    br_[m] = 0.0;
    if (!any && tier < 3) continue;
    solve_qp(Hr_, fr_, Ar_, br_, wsr_, qrr_);
    out.tier = tier;
    if (qrr_.status == QpStatus::optimal) break;
  }
  out.tau = qrr_.x.head<7>();
  out.slack = qrr_.x[7];
  std::ostringstream os;
  os << to_string(qr_.status) << "; conflicting rows:";
  for (int r = 0; r < m; ++r)
    if (qr_.status == QpStatus::infeasible && qr_.farkas[r] > 0.0) os << " " << row_name(r);
  os << "; relaxed QP (" << tier_name(out.tier) << ") " << to_string(qrr_.status) << ", slack "
     << format_double(out.slack) << " N m; relaxed:";
  const QpOptions qo;
  for (int r = 0; r < m; ++r) {
    const double viol = b_[r] - A_.row(r).dot(out.tau);
    if (viol > qo.feas_tol * (1.0 + std::abs(b_[r]))) {
      RowRelaxation x;
      x.row = row_name(r);
      x.amount = viol;
      x.tier = out.tier;
      out.relaxed.push_back(x);
      os << " " << x.row << " by " << format_double(viol) << " N m";
    }
  }
  out.reason = os.str();
  return out;
}

FrankaController::FrankaController(FrankaRobot& robot, const std::vector<SuperEllipsoid>& envelope,
                                   const std::vector<SuperEllipsoid>& barrier_sets, const FilterOptions& opt,
                                   double clearance, const std::string& name, FilterResult& res)
    : robot_(robot), envelope_(envelope), opt_(opt), dt_(1.0 / opt.rate),
      start_rotation_(robot.orientation_target()), qp_(envelope, barrier_sets, robot, opt, clearance, name) {
  const FrankaModel& m = robot.model();
  res.q_min = m.q_min;
  res.q_max = m.q_max;
  res.dq_max = m.dq_max;
  res.ddq_max = m.ddq_max;
  res.jerk_max = franka_jerk_max();
  res.tau_max = m.tau_max;
  res.taudot_max = franka_taudot_max();
  res.tau_before = qp_.tau_before();
  res.gain_ramp_time = robot.options().gain_ramp_time;
  if (qp_.whole_body())
    for (const auto& c : qp_.whole_body()->capsules()) res.body_names.push_back(c.name);
}

void FrankaController::begin_step(long k, double t, FilterResult& res) {
  qp_.begin_step();
  const FrankaLimitMargins mg = robot_.margins();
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
  res.clamped_steps = robot_.clamped_steps();
}

void FrankaController::set_tool_axis(const Eigen::Vector3d& axis) {
  robot_.set_orientation_target(rotation_with_tool_axis(start_rotation_, axis));
}

Vector7d FrankaController::nominal_torque(const Eigen::Vector3d& F, const ControlInput& in) const {
  return opt_.tracking == Tracking::decoupled ? robot_.decoupled_command(F, in.acceleration) : robot_.command(F);
}

ControlCommand FrankaController::command(const ControlInput& in) {
  ControlCommand c;
  if (opt_.method == FilterMethod::apf) {  // through the Franka's controller, then the joint-limit rows
    c.force = (in.nominal_tracking + apf_repulsion(envelope_, in.position, opt_.apf))
                  .cwiseMax(-opt_.force_limit)
                  .cwiseMin(opt_.force_limit);
    const auto c0 = std::chrono::steady_clock::now();
    const FrankaStep st = qp_.solve_limits(nominal_torque(c.force, in), opt_, dt_);
    c.qp_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
    record(st, in.t, c);
    return c;
  }
  c.force = in.nominal;  // no tip force of its own: the torque QP's nominal
  const auto c0 = std::chrono::steady_clock::now();
  const FrankaStep st = qp_.solve(nominal_torque(in.nominal, in), opt_, dt_);
  c.qp_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
  record(st, in.t, c);
  return c;
}

void FrankaController::record(const FrankaStep& st, double t, ControlCommand& c) {
  c.solved_qp = true;
  c.status = st.status;
  c.torque = st.tau;
  c.infeasible = st.infeasible;
  c.reason = st.reason;
  for (RowRelaxation x : st.relaxed) {
    x.t = t;
    ++relaxed_rows_;
    relaxed_max_[x.tier] = std::max(relaxed_max_[x.tier], x.amount);
    if (relaxations_.size() < FilterResult::kMaxRelaxationsListed) relaxations_.push_back(std::move(x));
  }
}

JointVector FrankaController::recorded_torque(const ControlCommand& c) const {
  return c.torque.cwiseMax(-robot_.model().tau_max).cwiseMin(robot_.model().tau_max);
}

double FrankaController::apply(const ControlCommand& c, double dt) {
  robot_.apply_torque(c.torque, dt);
  return robot_.last_integrate_seconds();
}

// The capsules rigid with the tool (frames 7 and 8: the orientation is held at its target),
// relative to the tip at the start pose.
std::vector<PlanBody> FrankaController::plan_bodies(const FilterOptions& opt) const {
  std::vector<PlanBody> bodies;
  if (!opt.whole_body.enabled) return bodies;
  FrankaFrames fr;
  const JointVector q = robot_.q();
  franka_frames(robot_.model(), Vector7d(q.head<7>()), fr);
  const Eigen::Vector3d tip = robot_.tip().position;
  for (const BodyCapsule& c : franka_body_capsules(opt.whole_body.tool_length, opt.whole_body.tool_radius)) {
    if (c.frame < 7) continue;  // links 4-6 move relative to the tool
    PlanBody b;
    b.a = fr.point(c.frame, c.a) - tip;
    b.b = fr.point(c.frame, c.b) - tip;
    b.radius = c.radius + opt.whole_body.clearance;
    bodies.push_back(b);
  }
  return bodies;
}

std::unique_ptr<BodyVerifier> FrankaController::body_verifier(const std::vector<SuperEllipsoid>& envelope,
                                                              const FilterOptions& opt, double clearance) const {
  if (!opt.whole_body.enabled) return nullptr;
  return std::make_unique<BodyVerifier>(envelope, robot_.model(), opt, clearance);
}

void FrankaController::finish(FilterResult& res) const {
  res.relaxations = relaxations_;
  res.relaxed_rows = relaxed_rows_;
  for (int i = 0; i < 4; ++i) res.relaxed_max[i] = relaxed_max_[i];
  if (qp_.whole_body()) {
    res.late_rows = qp_.whole_body()->late_rows();
    res.first_late = qp_.whole_body()->first_late();
  }
}

}  // namespace fg

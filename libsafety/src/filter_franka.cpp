#include "filter_franka.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <sstream>
#include <kdl/chain.hpp>

#include "formats/error.hpp"
#include "formats/io.hpp"
#include "safety/franka_ik.hpp"

namespace fg {

void check_reference_reachable(const FrankaModel& model, const Reference& ref, const std::string& name) {
  const std::size_t n = ref.t.size();
  const std::size_t stride = std::max<std::size_t>(1, n / 400);
  FrankaIkOptions io;  // each point seeded from the last reachable one's solution (faster)
  auto check = [&](std::size_t i) {
    const Eigen::Vector3d p(ref.x[i], ref.y[i], ref.z[i]);
    const FrankaIkResult ik = solve_franka_ik(model, p, io);
    io.use_seed = true;
    io.seed = ik.q;
    if (ik.status != FrankaIkResult::Status::ok)
      throw InputError(name + ": row " + std::to_string(i + 1) + ": point [" + format_double(p.x()) + ", " +
                       format_double(p.y()) + ", " + format_double(p.z()) + "] m is out of the arm's reach (" +
                       (ik.status == FrankaIkResult::Status::joint_limits
                            ? "the tool-vertical IK solution breaks a joint limit"
                            : "no tool-vertical IK solution") +
                       ")");
  };
  for (std::size_t i = 0; i < n; i += stride) check(i);
  check(n - 1);
}

FrankaFilterSide::FrankaFilterSide(const std::vector<SuperEllipsoid>& envelope,
                                   const std::vector<SuperEllipsoid>& tip_sets, FrankaRobot& robot,
                                   const FilterOptions& opt, double clearance, const std::string& name)
    : robot_(robot), tip_sets_(tip_sets) {
  if (opt.whole_body.enabled) wb_ = std::make_unique<WholeBodyRows>(envelope, opt.whole_body, clearance);
  franka_frames(robot.model(), robot.state().q, frames_);
  tau_before_ = robot.state().g;  // at rest: the gravity-compensating torque
  tau_prev_ = tau_before_;
  if (wb_) {
    const BodyCheck c = wb_->check(frames_);
    if (c.inside)
      throw InputError(name + ": row 1: start pose has " + wb_->capsules()[c.inside_capsule].name +
                       " inside superellipsoids[" + std::to_string(c.inside_superellipsoid) +
                       "] grown by its radius " + format_double(wb_->capsules()[c.inside_capsule].radius) +
                       " m (sigma " + format_double(c.inside_sigma) + ")");
  }
  const std::size_t nse = tip_sets.size();
  tip_psi2_free_.assign(nse, 0.0);
  tip_prev_psi2_.assign(nse, 0.0);
  tip_a_.assign(nse, ConstraintRows::Row::Zero());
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

void FrankaFilterSide::begin_step() { franka_frames(robot_.model(), robot_.state().q, frames_); }

BodyVerifier::BodyVerifier(const std::vector<SuperEllipsoid>& envelope, const FrankaModel& model,
                           const FilterOptions& opt, double clearance)
    : model_(model), wb_(envelope, opt.whole_body, clearance) {
  model_.chain = std::make_shared<const KDL::Chain>(*model.chain);
}

void BodyVerifier::check(FilterSample& s, FilterResult& res) {
  franka_frames(model_, Vector7d(s.q.head<7>()), frames_);
  const BodyCheck c = wb_.check(frames_, &res.body_min);
  const std::size_t n = wb_.capsules().size();
  if (res.body_min.size() != n) {
    res.body_min.assign(n, std::numeric_limits<double>::infinity());
    res.body_inside_samples.assign(n, 0);
    res.body_first_inside_t.assign(n, -1.0);
  }
  for (std::size_t i = 0; i < n; ++i) {
    res.body_min[i] = std::min(res.body_min[i], c.capsule_min[i]);
    if (c.capsule_inside[i] && res.body_inside_samples[i]++ == 0) res.body_first_inside_t[i] = s.t;
  }
  s.h_body_min = c.h_min;
  s.body_argmin = c.capsule;
  s.body_inside = c.inside;
  s.body_inside_capsule = c.inside_capsule;
  s.body_inside_superellipsoid = c.inside_superellipsoid;
  s.body_inside_sigma = c.inside_sigma;
}

std::string FrankaFilterSide::row_name(int r) const {
  const RowKind k = rows_.kind[r];
  const int i = rows_.index[r];
  if (k == RowKind::tip) return "barrier[" + std::to_string(i) + "]";
  if (k == RowKind::speed) return "speed-limit";
  if (k == RowKind::body && wb_)
    return wb_->capsules()[i / wb_->superellipsoids()].name + "/superellipsoids[" +
           std::to_string(i % wb_->superellipsoids()) + "]";
  return std::string(to_string(k)) + "[joint " + std::to_string(i + 1) + "]";
}

void FrankaFilterSide::build_rows(const Eigen::Vector3d& v_tip, const FilterOptions& opt, double dt) {
  const FrankaState& st = robot_.state();
  const Eigen::Matrix<double, 3, 7> Jp = st.J.topRows<3>();
  const Eigen::Vector3d drift = Jp * ddq0_ + st.dJdq.head<3>();  // tip acceleration at tau = 0
  const Eigen::Matrix<double, 3, 7> B = Jp * Minv_;
  rows_.clear();
  TipState ts;  // acceleration form (drift 0, B = I)
  ts.position = st.tip_position;
  ts.velocity = v_tip;
  for (std::size_t i = 0; i < tip_sets_.size(); ++i) {  // eq. 21 per super-ellipsoid
    BarrierRow br = barrier_row(tip_sets_[i], ts, 0.0, opt.barrier);
    ConstraintRows::Row a;
    accel_row_to_decision(br, drift, B, a);
    double margin = opt.margin_floor;  // sampled-data margin (filter.hpp)
    if (have_prev_) margin += opt.margin_gain * std::abs(br.psi2_free + a.dot(tau_prev_) - tip_prev_psi2_[i]);
    tip_psi2_free_[i] = br.psi2_free;
    tip_a_[i] = a;
    rows_.add(a, br.rhs + margin, RowKind::tip, static_cast<int>(i));
  }
  if (opt.speed_limit > 0.0) {  // h_v = vmax^2 - |v|^2: -2 v . pdd >= -gamma h_v
    const Eigen::Vector3d g = -2.0 * v_tip;
    rows_.add(B.transpose() * g,
              -opt.speed_gain * (opt.speed_limit * opt.speed_limit - v_tip.squaredNorm()) - g.dot(drift),
              RowKind::speed, 0);
  }
  if (wb_) wb_->append_rows(frames_, st.dq, ddq0_, Minv_, opt.barrier, opt.margin_floor, opt.margin_gain, rows_);
  JointAffineModel m;
  m.q = st.q;
  m.dq = st.dq;
  m.ddq0 = ddq0_;
  m.Bq = Minv_;
  m.Bt = Matrix7d::Identity();
  append_joint_limit_rows(robot_.model(), m, tau_prev_, ddq_prev_, dt, opt.joint_limits, rows_);
}

FrankaStep FrankaFilterSide::solve(const Eigen::Vector3d& Fn, const FilterOptions& opt, double dt) {
  const FrankaState& st = robot_.state();
  Minv_ = robot_.mass_inverse();  // exactly symmetric
  ddq0_ = -Minv_ * robot_.plant_bias();
  build_rows(st.J.topRows<3>() * st.dq, opt, dt);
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
  const Vector7d tau_nom = robot_.command(Fn);
  H_ = Minv_;
  f_ = -(Minv_ * tau_nom);
  solve_qp(H_, f_, A_, b_, ws_, qr_);
  FrankaStep out;
  out.status = qr_.status;
  if (qr_.status == QpStatus::optimal) {
    out.tau = qr_.x;
  } else {
    out.infeasible = true;
    Hr_.topLeftCorner<7, 7>() = Minv_;
    fr_.head<7>() = f_;
    Ar_.setZero(m + 1, 8);
    br_.resize(m + 1);
    for (int r = 0; r < m; ++r) {  // slack on every row but the torque box
      Ar_.block(r, 0, 1, 7) = A_.row(r);
      Ar_(r, 7) = rows_.kind[r] != RowKind::tau ? 1.0 : 0.0;
      br_[r] = b_[r];
    }
    Ar_(m, 7) = 1.0;  // s >= 0
    br_[m] = 0.0;
    solve_qp(Hr_, fr_, Ar_, br_, wsr_, qrr_);
    out.tau = qrr_.x.head<7>();
    out.slack = qrr_.x[7];
    std::ostringstream os;
    os << to_string(qr_.status) << "; conflicting rows:";
    for (int r = 0; r < m; ++r)
      if (qr_.status == QpStatus::infeasible && qr_.farkas[r] > 0.0) os << " " << row_name(r);
    os << "; relaxed QP " << to_string(qrr_.status) << ", slack " << format_double(out.slack) << " N m";
    out.reason = os.str();
  }
  for (std::size_t i = 0; i < tip_sets_.size(); ++i) tip_prev_psi2_[i] = tip_psi2_free_[i] + tip_a_[i].dot(out.tau);
  if (wb_) wb_->commit(rows_, out.tau);
  tau_prev_ = out.tau;
  ddq_prev_ = ddq0_ + Minv_ * out.tau;
  have_prev_ = true;
  return out;
}

}  // namespace fg

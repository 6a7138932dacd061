#include "point_controller.hpp"

#include <chrono>
#include <sstream>

#include "formats/io.hpp"
#include "safety/apf.hpp"
#include "safety/barrier.hpp"

namespace fg {

ForceQp::ForceQp(int nse, const FilterOptions& opt)
    : nse_(nse), nb_(nse + (opt.speed_limit > 0.0 ? 1 : 0)), A_(nb_ + 6, 3), Ar_(nb_ + 7, 4), b_(nb_ + 6),
      br_(nb_ + 7), f_(3), fr_(4), Hr_(Eigen::MatrixXd::Identity(4, 4)), ws_(3, nb_ + 6), wsr_(4, nb_ + 7),
      rows_(nse, opt.margin_floor, opt.margin_gain) {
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

Eigen::Vector3d ForceQp::solve(const TipState& tip, const Eigen::Vector3d& Fn, const std::vector<SuperEllipsoid>& bset,
                               const FilterOptions& opt, ControlCommand& c) {
  if (nb_ > nse_) {
    // h_v = vmax^2 - |v|^2 (relative degree 1): -2 v.(drift + B F) >= -gamma h_v.
    const Eigen::Vector3d a = -2.0 * (tip.B.transpose() * tip.velocity);
    const double rhs = -opt.speed_gain * (opt.speed_limit * opt.speed_limit - tip.velocity.squaredNorm()) +
                       2.0 * tip.velocity.dot(tip.drift);
    const double na = a.norm();
    A_.row(nse_) = na > 1e-300 ? Eigen::RowVector3d(a.transpose() / na) : Eigen::RowVector3d::Zero();
    b_[nse_] = na > 1e-300 ? rhs / na : (rhs > 0.0 ? 1.0 : -1.0);
  }
  rows_.begin_step();
  for (int i = 0; i < nse_; ++i) {
    const BarrierRow br = barrier_row(bset[i], tip, 0.0, opt.barrier);  // eq. 21
    const double rhs = rows_.rhs(i, br.psi2_free, br.a);
    // Unit-norm rows (in N): tolerances and the relaxed slack get the units of force.
    const double na = br.a.norm();
    const double sc = na > 1e-300 ? 1.0 / na : 0.0;
    A_.row(i) = sc * br.a.transpose();
    b_[i] = na > 1e-300 ? sc * rhs : (rhs > 0.0 ? 1.0 : -1.0);
  }
  f_ = -Fn;
  const auto c0 = std::chrono::steady_clock::now();
  solve_qp(Eigen::MatrixXd(), f_, A_, b_, ws_, qr_, qo_);
  const bool ok = qr_.status == QpStatus::optimal;
  if (!ok) {
    for (int i = 0; i < nb_; ++i) {
      Ar_.block<1, 3>(i, 0) = A_.row(i);
      br_[i] = b_[i];
    }
    fr_ << -Fn, 0.0;
    solve_qp(Hr_, fr_, Ar_, br_, wsr_, qrr_);
  }
  c.qp_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
  c.solved_qp = true;
  c.status = qr_.status;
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
    c.infeasible = true;
    c.reason = os.str();
  }
  rows_.commit(F);
  return F;
}

PointController::PointController(Robot& robot, const std::vector<SuperEllipsoid>& envelope,
                                 const std::vector<SuperEllipsoid>& barrier_sets, const FilterOptions& opt)
    : robot_(robot), envelope_(envelope), bset_(barrier_sets), opt_(opt), qp_(static_cast<int>(barrier_sets.size()), opt) {}

ControlCommand PointController::command(const ControlInput& in) {
  ControlCommand c;
  if (opt_.method == FilterMethod::apf)
    c.force = (in.nominal_tracking + apf_repulsion(envelope_, in.position, opt_.apf))
                  .cwiseMax(-opt_.force_limit)
                  .cwiseMin(opt_.force_limit);
  else
    c.force = qp_.solve(robot_.tip(), in.nominal, bset_, opt_, c);
  return c;
}

double PointController::apply(const ControlCommand& c, double dt) {
  const auto p0 = std::chrono::steady_clock::now();
  robot_.step(c.force, dt);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - p0).count();
}

}  // namespace fg

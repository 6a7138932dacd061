#include "safety/franka_robot.hpp"

#include <chrono>
#include <Eigen/Geometry>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "formats/error.hpp"
#include "safety/franka_ik.hpp"

namespace fg {
namespace {

// Rotation vector r (base frame) with exp([r]x) R = R_target: the orientation error.
Eigen::Vector3d rotation_error(const Eigen::Matrix3d& R, const Eigen::Matrix3d& R_target) {
  const Eigen::AngleAxisd aa(R_target * R.transpose());
  return aa.angle() * aa.axis();
}

void check_options(const FrankaRobotOptions& o) {
  const double gains[] = {o.orientation_stiffness,           o.orientation_damping,
                          o.posture_stiffness,               o.posture_damping,
                          o.decoupled_orientation_stiffness, o.decoupled_orientation_damping};
  for (double g : gains) {
    if (!(g >= 0.0) || !std::isfinite(g)) throw std::invalid_argument("FrankaRobot: gains must be finite and >= 0");
  }
  if (o.substeps < 1) throw std::invalid_argument("FrankaRobot: substeps must be >= 1");
  if (!(o.decoupled_sigma_low >= 0.0 && o.decoupled_sigma_high > o.decoupled_sigma_low) ||
      !std::isfinite(o.decoupled_sigma_high))
    throw std::invalid_argument("FrankaRobot: need 0 <= decoupled_sigma_low < decoupled_sigma_high");
  if (!(o.decoupled_damping >= 0.0) || !std::isfinite(o.decoupled_damping))
    throw std::invalid_argument("FrankaRobot: decoupled_damping must be finite and >= 0");
  if (!(o.gain_ramp_time >= 0.0) || !std::isfinite(o.gain_ramp_time))
    throw std::invalid_argument("FrankaRobot: gain ramp time must be finite and >= 0");
}

}  // namespace

FrankaRobot::FrankaRobot(const FrankaRobotOptions& opt)
    : opt_((check_options(opt), opt)), model_(make_franka_model(opt.model)), state_(model_), scratch_(model_) {
  posture_target_ = model_.q_ready;
  set_state(model_.q_ready, Vector7d::Zero());
}

FrankaRobot::~FrankaRobot() = default;

void FrankaRobot::reset(const Eigen::Vector3d& tip) {
  if (!tip.allFinite()) throw InputError("unreachable start point: not finite");
  const FrankaIkResult ik = solve_franka_ik(model_, tip);
  if (ik.status != FrankaIkResult::Status::ok) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "unreachable start point [%.6g, %.6g, %.6g] m: %s", tip.x(), tip.y(), tip.z(),
                  ik.status == FrankaIkResult::Status::joint_limits
                      ? "the tool-vertical IK solution breaks a joint limit"
                      : "no tool-vertical IK solution near the ready pose");
    throw InputError(buf);
  }
  set_state(ik.q, Vector7d::Zero());
  // Target = the q_ready tool orientation exactly (the IK met it to 1e-7 rad).
  FrankaState ready(model_);
  update_franka_state(model_, model_.q_ready, Vector7d::Zero(), ready, FrankaUpdate::kinematics);
  R_target_ = ready.tip_rotation;
  refresh();
  tau_unclamped_ = command(Eigen::Vector3d::Zero());
  tau_ = tau_unclamped_.cwiseMax(-model_.tau_max).cwiseMin(model_.tau_max);
}

void FrankaRobot::reset(const Eigen::Vector3d& tip, const Eigen::Matrix3d& rotation) {
  if (!tip.allFinite()) throw InputError("unreachable start point: not finite");
  FrankaIkOptions io;
  io.rotation = rotation;
  const FrankaIkResult ik = solve_franka_ik(model_, tip, io);
  if (ik.status != FrankaIkResult::Status::ok) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "unreachable start point [%.6g, %.6g, %.6g] m: %s", tip.x(), tip.y(), tip.z(),
                  ik.status == FrankaIkResult::Status::joint_limits
                      ? "the IK solution at the row's tool axis breaks a joint limit"
                      : "no IK solution at the row's tool axis near the ready pose");
    throw InputError(buf);
  }
  set_state(ik.q, Vector7d::Zero());
  R_target_ = rotation;
  refresh();
  tau_unclamped_ = command(Eigen::Vector3d::Zero());
  tau_ = tau_unclamped_.cwiseMax(-model_.tau_max).cwiseMin(model_.tau_max);
}

void FrankaRobot::set_posture_target(const Vector7d& q) {
  if (!q.allFinite()) throw std::invalid_argument("FrankaRobot::set_posture_target: not finite");
  posture_target_ = q;
  refresh();
}

void FrankaRobot::set_orientation_target(const Eigen::Matrix3d& rotation) {
  if (!rotation.allFinite()) throw std::invalid_argument("FrankaRobot::set_orientation_target: not finite");
  R_target_ = rotation;
  refresh();
}

Eigen::Matrix3d rotation_with_tool_axis(const Eigen::Matrix3d& R0, const Eigen::Vector3d& axis) {
  const Eigen::Vector3d z = R0.col(2), a = axis.normalized();
  const Eigen::Vector3d c = z.cross(a);
  const double s = c.norm(), d = z.dot(a);
  if (s < 1e-12) {
    if (d > 0.0) return R0;
    return Eigen::AngleAxisd(M_PI, R0.col(0)).toRotationMatrix() * R0;
  }
  return Eigen::AngleAxisd(std::atan2(s, d), c / s).toRotationMatrix() * R0;
}

void FrankaRobot::set_state(const Vector7d& q, const Vector7d& dq) {
  if (!q.allFinite() || !dq.allFinite()) throw std::invalid_argument("FrankaRobot::set_state: non-finite state");
  update_franka_state(model_, q, dq, state_, FrankaUpdate::kinematics);
  R_target_ = state_.tip_rotation;
  time_ = 0.0;
  refresh();
  tau_unclamped_ = command(Eigen::Vector3d::Zero());
  tau_ = tau_unclamped_.cwiseMax(-model_.tau_max).cwiseMin(model_.tau_max);
  clamped_steps_ = 0;
  last_clamped_ = false;
}

namespace {
// M^-1 = L^-T L^-1 from M's Cholesky factor L, by fixed-size loops (Eigen's solve against an
// identity takes its general blocked path, a sizeable share of the refresh at 7 x 7:
// scripts/filter_profile.sh).
// Exactly symmetric: the lower triangle is computed and mirrored.
Matrix7d cholesky_inverse(const Matrix7d& L) {  // L: the lower triangle (the rest is ignored)
  Matrix7d Li = Matrix7d::Zero();  // L^-1, lower triangular (forward substitution per column)
  for (int j = 0; j < 7; ++j) {
    Li(j, j) = 1.0 / L(j, j);
    for (int i = j + 1; i < 7; ++i) {
      double v = 0.0;
      for (int k = j; k < i; ++k) v += L(i, k) * Li(k, j);
      Li(i, j) = -v / L(i, i);
    }
  }
  Matrix7d Mi;
  for (int j = 0; j < 7; ++j)
    for (int i = j; i < 7; ++i) {
      double v = 0.0;
      for (int k = i; k < 7; ++k) v += Li(k, i) * Li(k, j);
      Mi(i, j) = Mi(j, i) = v;
    }
  return Mi;
}
}  // namespace

void FrankaRobot::refresh() {
  FrankaState& s = state_;
  update_franka_state(model_, s.q, s.dq, s);
  const auto Jp = s.J.topRows<3>();
  const auto Jo = s.J.bottomRows<3>();
  llt_.compute(s.M);
  Minv_ = cholesky_inverse(llt_.matrixLLT());
  const Eigen::Matrix<double, 7, 6> Minv_JT = Minv_ * s.J.transpose();
  Minv_JpT_ = Minv_JT.leftCols<3>();

  // Orientation PD (fixed target: tool vertical, fixed yaw).
  const Eigen::Vector3d w = Jo * s.dq;
  const Eigen::Vector3d f_ori = opt_.orientation_stiffness * rotation_error(s.tip_rotation, R_target_) -
                                opt_.orientation_damping * w;
  double ramp = 1.0;  // FrankaRobotOptions::gain_ramp_time
  if (opt_.gain_ramp_time > 0.0 && time_ < opt_.gain_ramp_time) {
    const double u = time_ / opt_.gain_ramp_time;
    ramp = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
  }
  a_ori_ = ramp * (opt_.decoupled_orientation_stiffness * rotation_error(s.tip_rotation, R_target_) -
                   opt_.decoupled_orientation_damping * w);
  const Vector7d tau_ori = ramp * (Jo.transpose() * f_ori);

  // Null-space posture: tau_null = tau0 - J^T Lambda J M^-1 tau0.
  const Vector7d tau0 = opt_.posture_stiffness * (posture_target_ - s.q) - opt_.posture_damping * s.dq;
  A_ = s.J * Minv_JT;  // J M^-1 J^T = Lambda^-1
  A_ldlt_.compute(A_);
  const Eigen::Matrix<double, 6, 1> JMt0 = s.J * llt_.solve(tau0);
  tau_null_ = ramp * (tau0 - s.J.transpose() * A_ldlt_.solve(JMt0));

  tau_task_ = tau_ori + tau_null_ + s.Cdq + s.g;
  const Vector7d tau_f = opt_.friction ? model_.friction(s.dq) : Vector7d::Zero();
  ddq_free_ = llt_.solve(tau_ori + tau_null_ - tau_f);

  tip_.position = s.tip_position;
  tip_.velocity = Jp * s.dq;
  tip_.B = Jp * Minv_JpT_;
  tip_.B = 0.5 * (tip_.B + tip_.B.transpose()).eval();
  tip_.drift = Jp * ddq_free_ + s.dJdq.head<3>();
}

double FrankaRobot::decoupled_weight() const {
  // J's smallest singular value from the eigenvalues of J J^T.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(state_.J * state_.J.transpose(),
                                                                      Eigen::EigenvaluesOnly);
  const double sigma = std::sqrt(std::max(0.0, es.eigenvalues()(0)));
  const double u = std::clamp((sigma - opt_.decoupled_sigma_low) / (opt_.decoupled_sigma_high - opt_.decoupled_sigma_low),
                              0.0, 1.0);
  return u * u * (3.0 - 2.0 * u);
}

Vector7d FrankaRobot::command(const Eigen::Vector3d& F) const {
  return state_.J.topRows<3>().transpose() * F + tau_task_;
}

Vector7d FrankaRobot::decoupled_command(const Eigen::Vector3d& F, const Eigen::Vector3d& a_ref) const {
  const FrankaState& s = state_;
  Eigen::Matrix<double, 6, 1> a;
  a.head<3>() = a_ref + A_.topLeftCorner<3, 3>() * F;
  a.tail<3>() = a_ori_;
  a -= s.dJdq;
  if (opt_.friction) a += s.J * llt_.solve(model_.friction(s.dq));  // the friction's pull on the task only
  const double w = decoupled_weight();  // A^-1, damped near singularities
  const Eigen::Matrix<double, 6, 1> x =
      w >= 1.0 ? Eigen::Matrix<double, 6, 1>(A_ldlt_.solve(a))
               : Eigen::Matrix<double, 6, 1>(
                     (A_ + (opt_.decoupled_damping * (1.0 - w)) * Eigen::Matrix<double, 6, 6>::Identity()).ldlt().solve(a));
  return s.J.transpose() * x + tau_null_ + s.Cdq + s.g;
}

void FrankaRobot::step(const Eigen::Vector3d& F, double dt) {
  if (!F.allFinite()) throw std::invalid_argument("FrankaRobot::step: force is not finite");
  apply_torque(command(F), dt);
}

Vector7d FrankaRobot::plant_bias() const {
  const Vector7d tau_f = opt_.friction ? model_.friction(state_.dq) : Vector7d::Zero();
  return state_.Cdq + state_.g + tau_f;
}

void FrankaRobot::apply_torque(const Vector7d& tau, double dt) {
  if (!tau.allFinite()) throw std::invalid_argument("FrankaRobot::apply_torque: torque is not finite");
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("FrankaRobot::step: dt must be positive");
  tau_unclamped_ = tau;
  tau_ = tau_unclamped_.cwiseMax(-model_.tau_max).cwiseMin(model_.tau_max);
  last_clamped_ = (tau_ != tau_unclamped_);
  if (last_clamped_) ++clamped_steps_;

  const FrankaState& s = state_;
  const Vector7d tau_f = opt_.friction ? model_.friction(s.dq) : Vector7d::Zero();
  const Vector7d ddq0 = llt_.solve(tau_ - s.Cdq - s.g - tau_f);
  Vector7d q = s.q, dq = s.dq;
  FrankaIntegrateOptions io;
  io.substeps = opt_.substeps;
  io.friction = opt_.friction;
  const auto t0 = std::chrono::steady_clock::now();
  franka_integrate(model_, scratch_, q, dq, tau_, dt, io, &ddq0);
  last_integrate_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  state_.q = q;
  state_.dq = dq;
  time_ += dt;
  refresh();
}

FrankaLimitMargins FrankaRobot::margins() const {
  FrankaLimitMargins m;
  m.position = m.velocity = m.torque = INFINITY;
  for (int i = 0; i < 7; ++i) {
    const double p = std::min(state_.q[i] - model_.q_min[i], model_.q_max[i] - state_.q[i]);
    const double v = model_.dq_max[i] - std::abs(state_.dq[i]);
    const double t = model_.tau_max[i] - std::abs(tau_unclamped_[i]);
    if (p < m.position) {
      m.position = p;
      m.position_joint = i;
    }
    if (v < m.velocity) {
      m.velocity = v;
      m.velocity_joint = i;
    }
    if (t < m.torque) {
      m.torque = t;
      m.torque_joint = i;
    }
  }
  return m;
}

}  // namespace fg

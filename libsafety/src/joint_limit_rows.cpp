#include "safety/joint_limit_rows.hpp"

#include <stdexcept>

namespace fg {

const char* to_string(RowKind k) {
  switch (k) {
    case RowKind::tip: return "barrier";
    case RowKind::speed: return "speed-limit";
    case RowKind::body: return "body";
    case RowKind::q_lower: return "q-min";
    case RowKind::q_upper: return "q-max";
    case RowKind::dq: return "dq-max";
    case RowKind::tau: return "tau-max";
    case RowKind::dtau: return "dtau-max";
    case RowKind::ddq: return "ddq-max";
    case RowKind::jerk: return "jerk-max";
  }
  return "?";
}

Vector7d franka_jerk_max() {
  Vector7d j;
  j << 7500, 3750, 5000, 6250, 7500, 10000, 10000;  // panda.md 3 (frankaemika/docs)
  return j;
}

Vector7d franka_taudot_max() { return Vector7d::Constant(1000.0); }  // panda.md 3

JointLimitTargets joint_limit_targets(const FrankaModel& model, double dt, const JointLimitOptions& opt) {
  JointLimitTargets t;
  // libfranka 0.8.0 rate_limiting.h: kLimitEps = 1e-3, 3 lost packets at kDeltaT = 1e-3 s.
  t.dq = (model.dq_max.array() - 1e-3 - 3.0 * 1e-3 * model.ddq_max.array()) * (1.0 - opt.velocity_fraction);
  t.tau = model.tau_max * (1.0 - opt.torque_fraction);
  t.dtau = franka_taudot_max() * dt * (1.0 - opt.dtau_fraction);
  t.ddq = model.ddq_max * (1.0 - opt.ddq_fraction);
  t.jerk = franka_jerk_max() * (1.0 - opt.jerk_fraction);
  return t;
}

void append_joint_limit_rows(const FrankaModel& model, const JointAffineModel& m, const Vector7d& tau_prev,
                             const Vector7d& ddq_prev, double dt, const JointLimitOptions& opt,
                             ConstraintRows& rows) {
  if (!(dt > 0.0)) throw std::invalid_argument("append_joint_limit_rows: dt must be > 0");
  if (!opt.enabled) return;
  const JointLimitTargets L = joint_limit_targets(model, dt, opt);
  const double b1 = opt.position_alpha1, b2 = opt.position_alpha2;
  for (int i = 0; i < 7; ++i) {
    const ConstraintRows::Row bq = m.Bq.row(i).transpose(), bt = m.Bt.row(i).transpose();
    for (int sgn : {1, -1}) {
      // position: h = sgn (q - lim), hd = sgn dq, hdd = sgn (ddq0 + bq.F)
      const double lim = sgn > 0 ? model.q_min[i] + opt.position_margin : model.q_max[i] - opt.position_margin;
      const double h = sgn * (m.q[i] - lim), hd = sgn * m.dq[i];
      rows.add(double(sgn) * bq, -sgn * m.ddq0[i] - (b1 + b2) * hd - b1 * b2 * h,
               sgn > 0 ? RowKind::q_lower : RowKind::q_upper, i);
      // velocity: h = lim - sgn dq, hd = -sgn ddq  ->  -sgn bq.F >= sgn ddq0 - gain h
      rows.add(-double(sgn) * bq, sgn * m.ddq0[i] - opt.velocity_gain * (L.dq[i] - sgn * m.dq[i]), RowKind::dq, i);
      rows.add(-double(sgn) * bt, sgn * m.tau0[i] - L.tau[i], RowKind::tau, i);
      rows.add(-double(sgn) * bt, sgn * (m.tau0[i] - tau_prev[i]) - L.dtau[i], RowKind::dtau, i);
      rows.add(-double(sgn) * bq, sgn * m.ddq0[i] - L.ddq[i], RowKind::ddq, i);
      rows.add(-double(sgn) * bq, sgn * (m.ddq0[i] - ddq_prev[i]) - L.jerk[i] * dt, RowKind::jerk, i);
    }
  }
}

}  // namespace fg

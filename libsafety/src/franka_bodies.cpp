#include "safety/franka_bodies.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <kdl/chain.hpp>
#include <kdl/frames.hpp>
#include <stdexcept>

namespace fg {

std::vector<BodyCapsule> franka_body_capsules(double tool_length, double tool_radius) {
  if (!(tool_length > 0.0) || !std::isfinite(tool_length))
    throw std::invalid_argument("tool length must be > 0 m, got " + std::to_string(tool_length));
  if (!(tool_radius > 0.0) || !std::isfinite(tool_radius))
    throw std::invalid_argument("tool radius must be > 0 m, got " + std::to_string(tool_radius));
  using V = Eigen::Vector3d;
  // collision_capsule(centre c, axis u, length l, radius r): segment c +- u l/2 (franka_arm.xacro).
  auto cap = [](const char* name, int frame, V c, V u, double l, double r) {
    return BodyCapsule{name, frame, c - 0.5 * l * u, c + 0.5 * l * u, r};
  };
  const double s = std::sqrt(0.5);  // link7's rpy (0 0 pi/4) turns its x-axis capsule
  return {
      BodyCapsule{"tool", 8, V::Zero(), V(0, 0, tool_length), tool_radius},
      cap("link7a", 7, V(0, 0, 0.01), V::UnitZ(), 0.14, 0.04),
      cap("link7b", 7, V(0.06 * s, 0.06 * s, 0.082), V(s, s, 0), 0.01, 0.03),
      cap("link6", 6, V(0, 0, -0.03), V::UnitZ(), 0.08, 0.05),
      cap("link5a", 5, V(0, 0, -0.26), V::UnitZ(), 0.10, 0.06),
      cap("link5b", 5, V(0, 0.08, -0.13), V::UnitZ(), 0.14, 0.025),
      cap("link4", 4, V(0, 0, 0), V::UnitZ(), 0.12, 0.06),
  };
}

void franka_frames(const FrankaModel& model, const Vector7d& q, FrankaFrames& out) {
  out.R[0].setIdentity();
  out.o[0].setZero();
  const KDL::Chain& chain = *model.chain;
  for (int i = 0; i < 8; ++i) {  // 7 joints, then the fixed flange segment
    const KDL::Frame f = chain.getSegment(static_cast<unsigned>(i)).pose(i < 7 ? q[i] : 0.0);
    Eigen::Matrix3d Ri;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) Ri(r, c) = f.M(r, c);
    out.o[i + 1] = out.o[i] + out.R[i] * Eigen::Vector3d(f.p.x(), f.p.y(), f.p.z());
    out.R[i + 1] = out.R[i] * Ri;
  }
}

Eigen::Matrix<double, 3, 7> point_jacobian(const FrankaFrames& fr, int f, const Eigen::Vector3d& p) {
  Eigen::Matrix<double, 3, 7> J = Eigen::Matrix<double, 3, 7>::Zero();
  const int last = std::min(f, 7);
  for (int j = 1; j <= last; ++j) J.col(j - 1) = fr.R[j].col(2).cross(p - fr.o[j]);
  return J;
}

Eigen::Vector3d point_bias_acceleration(const FrankaFrames& fr, int f, const Eigen::Vector3d& p,
                                        const Vector7d& dq) {
  FrankaOriginVelocities fv;
  franka_origin_velocities(fr, dq, fv);
  return point_bias_acceleration(fr, fv, f, p, dq);
}

void franka_origin_velocities(const FrankaFrames& fr, const Vector7d& dq, FrankaOriginVelocities& out) {
  out.vo[0].setZero();
  for (int j = 1; j <= 7; ++j) {
    Eigen::Vector3d voj = Eigen::Vector3d::Zero();  // velocity of o_j: joints k < j
    for (int k = 1; k < j; ++k) voj += dq[k - 1] * fr.R[k].col(2).cross(fr.o[j] - fr.o[k]);
    out.vo[j] = voj;
  }
}

Eigen::Vector3d point_bias_acceleration(const FrankaFrames& fr, const FrankaOriginVelocities& fv, int f,
                                        const Eigen::Vector3d& p, const Vector7d& dq) {
  // Column j of J is z_j x (p - o_j); z_j and o_j are fixed in link j-1 (and z_j in link j), so
  // d/dt z_j = w_j x z_j and d/dt (p - o_j) = v_p - v_oj, with w_j = sum_{k<=j} z_k dq_k.
  const int last = std::min(f, 7);
  Eigen::Vector3d vp = Eigen::Vector3d::Zero();
  for (int j = 1; j <= last; ++j) vp += dq[j - 1] * fr.R[j].col(2).cross(p - fr.o[j]);
  Eigen::Vector3d w = Eigen::Vector3d::Zero(), acc = Eigen::Vector3d::Zero();
  for (int j = 1; j <= last; ++j) {
    const Eigen::Vector3d z = fr.R[j].col(2);
    w += dq[j - 1] * z;
    acc += dq[j - 1] * (w.cross(z).cross(p - fr.o[j]) + z.cross(vp - fv.vo[j]));
  }
  return acc;
}

}  // namespace fg

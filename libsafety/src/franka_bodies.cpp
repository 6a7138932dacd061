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
  // Links 1-7, each in its own frame: fitted to franka_description's visual meshes
  // (testdata/franka/meshes) with every vertex and triangle inside, certified by
  // libsafety/tests/links/franka_link_bodies_test.cpp. Regenerate with
  //   cmake --build build --target fit_franka_links &&
  //   build/bin/fit_franka_links --meshes testdata/franka/meshes --capsules 2 --table
  return {
      BodyCapsule{"tool", 8, V::Zero(), V(0, 0, tool_length), tool_radius},
// BEGIN TABLE
      BodyCapsule{"link1a", 1, V(0.0000, -0.0531, -0.0003), V(0.0026, -0.0466, -0.0293), 0.0765},
      BodyCapsule{"link1b", 1, V(0.0000, 0.0000, -0.1636), V(0.0011, -0.0172, -0.0889), 0.0621},
      BodyCapsule{"link2a", 2, V(0.0003, -0.0038, 0.0518), V(0.0027, -0.0268, 0.0460), 0.0782},
      BodyCapsule{"link2b", 2, V(0.0000, -0.1657, 0.0000), V(-0.0005, -0.0892, 0.0161), 0.0620},
      BodyCapsule{"link3a", 3, V(0.0747, 0.0334, -0.0100), V(0.0825, 0.0424, 0.0000), 0.0693},
      BodyCapsule{"link3b", 3, V(0.0094, -0.0027, -0.0599), V(0.0000, 0.0000, -0.0997), 0.0592},
      BodyCapsule{"link4a", 4, V(-0.0078, 0.0106, 0.0340), V(0.0000, 0.0000, 0.0424), 0.0693},
      BodyCapsule{"link4b", 4, V(-0.0730, 0.0601, -0.0021), V(-0.0825, 0.1025, 0.0000), 0.0593},
      BodyCapsule{"link5a", 5, V(-0.0021, 0.0795, -0.0871), V(0.0000, 0.0000, -0.2390), 0.0587},
      BodyCapsule{"link5b", 5, V(0.0000, 0.0496, 0.0000), V(0.0019, 0.0867, -0.0050), 0.0588},
      BodyCapsule{"link6a", 6, V(0.0033, -0.0015, 0.0101), V(0.0787, 0.0285, 0.0000), 0.0574},
      BodyCapsule{"link6b", 6, V(0.0962, -0.0186, -0.0013), V(0.0859, -0.0310, 0.0028), 0.0514},
      BodyCapsule{"link7a", 7, V(-0.0050, -0.0039, 0.0744), V(0.0228, 0.0178, 0.0806), 0.0500},
      BodyCapsule{"link7b", 7, V(0.0341, 0.0624, 0.0816), V(0.0622, 0.0340, 0.0820), 0.0218},
// END TABLE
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

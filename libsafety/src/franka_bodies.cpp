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
      BodyCapsule{"link1a", 1, V(0.0000, 0.0000, -0.1646), V(-0.0013, -0.0276, -0.0083), 0.0616},
      BodyCapsule{"link1b", 1, V(-0.0008, -0.0581, -0.0081), V(0.0000, -0.0499, 0.0000), 0.0742},
      BodyCapsule{"link2a", 2, V(0.0000, -0.1643, 0.0000), V(-0.0011, -0.0280, 0.0217), 0.0627},
      BodyCapsule{"link2b", 2, V(0.0000, 0.0000, 0.0452), V(0.0013, -0.0106, 0.0653), 0.0711},
      BodyCapsule{"link3a", 3, V(0.0742, 0.0329, -0.0094), V(0.0825, 0.0424, 0.0000), 0.0693},
      BodyCapsule{"link3b", 3, V(0.0000, 0.0000, -0.0994), V(0.0094, -0.0026, -0.0602), 0.0593},
      BodyCapsule{"link4a", 4, V(-0.0087, 0.0107, 0.0320), V(0.0000, 0.0000, 0.0424), 0.0693},
      BodyCapsule{"link4b", 4, V(-0.0734, 0.0603, -0.0027), V(-0.0825, 0.1030, 0.0000), 0.0591},
      BodyCapsule{"link5a", 5, V(-0.0033, 0.0802, -0.0865), V(0.0000, 0.0000, -0.2389), 0.0587},
      BodyCapsule{"link5b", 5, V(0.0000, 0.0498, 0.0000), V(0.0019, 0.0864, -0.0051), 0.0589},
      BodyCapsule{"link6a", 6, V(0.0040, -0.0017, 0.0089), V(0.0787, 0.0284, 0.0002), 0.0576},
      BodyCapsule{"link6b", 6, V(0.0954, -0.0166, 0.0006), V(0.0867, -0.0290, 0.0025), 0.0520},
      BodyCapsule{"link7a", 7, V(-0.0047, -0.0040, 0.0747), V(0.0111, 0.0093, 0.0775), 0.0500},
      BodyCapsule{"link7b", 7, V(0.0348, 0.0514, 0.0823), V(0.0516, 0.0364, 0.0815), 0.0312},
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

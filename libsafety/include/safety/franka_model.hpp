// The Franka Emika Panda (FER) as constants: the kinematic and dynamic chain, limits and joint
// friction, built from testdata/franka/panda.json (embedded in the library at build time;
// sources in testdata/franka/panda.md). Never changes after construction; the per-step
// scratch space is FrankaState (franka_state.hpp), as Pinocchio splits Model and Data.
//
// Chain (orocos-kdl), base frame = Franka base frame, z up, metres:
//   7 revolute segments, modified DH (Craig): T(i-1,i) = RotX(alpha) TransX(a) RotZ(q_i) TransZ(d),
//   KDL::Frame::DH_Craig1989(a, alpha, d, 0); link i carries Gaz et al. 2019's p-hat mass,
//   centre of mass and barycentric inertia, all in DH frame i;
//   then a fixed flange segment (d = 0.107 m, massless);
//   then a fixed tool segment: the tool tip (endoscope tip) at `tool_offset` in the flange
//   frame, carrying the endoscope as a separate rigid body (see FrankaModelOptions).
// The chain's tip frame is the tool-tip frame, with the flange's orientation: at q_ready its
// z axis points straight down.
#pragma once
#include <Eigen/Core>
#include <memory>

namespace KDL {
class Chain;
}

namespace fg {

using Vector7d = Eigen::Matrix<double, 7, 1>;
using Matrix7d = Eigen::Matrix<double, 7, 7>;

struct FrankaModelOptions {
  // Tool tip in the flange frame (m). Default: 0.10 m along flange z (a short rigid
  // endoscope mounted on the flange axis).
  Eigen::Vector3d tool_offset = Eigen::Vector3d(0.0, 0.0, 0.10);
  // Endoscope mass (kg), modelled as a uniform thin rod from the flange to the tip plus nothing
  // else: centre of mass at tool_offset / 2, inertia m L^2 / 12 about the two axes normal to the
  // rod. Default 0.1 kg (a light rigid scope with its holder). 0 gives the bare Gaz et al. arm,
  // which is what panda.json's test vectors are computed for.
  double tool_mass = 0.1;
  // Gravity in the base frame (m/s^2).
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, -9.81);
};

struct FrankaModel {
  // The chain described above (7 joints, 9 segments: 7 links, flange, tool).
  std::shared_ptr<const KDL::Chain> chain;
  int n_joints = 7;
  int n_segments = 9;
  FrankaModelOptions options;

  Vector7d q_ready;                          // rad, libfranka's 'ready' pose
  Vector7d q_min, q_max;                     // rad
  Vector7d dq_max;                           // rad/s
  Vector7d ddq_max;                          // rad/s^2
  Vector7d tau_max;                          // N m (symmetric: |tau_i| <= tau_max_i)
  Vector7d friction_phi1;                    // N m     (Gaz et al. 2019, supplement Table I)
  Vector7d friction_phi2;                    // s/rad
  Vector7d friction_phi3;                    // rad/s
  double cartesian_velocity_max = 1.7;       // m/s  (docs, "Limits for Panda")
  double cartesian_acceleration_max = 13.0;  // m/s^2

  // Joint friction torque (N m) at joint velocity dq, opposing motion, zero at rest:
  // tau_f,j = phi1/(1+exp(-phi2 (dq+phi3))) - phi1/(1+exp(-phi2 phi3))   (panda.md 5.3)
  Vector7d friction(const Vector7d& dq) const;
  Vector7d friction_at_rest_offset;  // phi1/(1+exp(-phi2 phi3)), N m: friction()'s constant term
};

// The Panda from the embedded panda.json with the given tool. Throws std::invalid_argument
// for a negative or non-finite tool mass or a non-finite offset.
FrankaModel make_franka_model(const FrankaModelOptions& opt = {});

}  // namespace fg

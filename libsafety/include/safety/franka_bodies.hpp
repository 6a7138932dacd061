// The Franka's whole body as capsules, and the kinematics of points fixed to its links: what the
// whole-body barrier rows (whole_body_rows.hpp) and the whole-body check need.
//
// Frames (base frame, metres): frame 0 = base, frame i = Craig DH frame i of link i (i = 1..7,
// joint i turns about its z axis through its origin, panda.md 1), frame 8 = flange (frame 7
// moved 0.107 m along z; same orientation), so the URDF link frames of franka_description.
// Capsule = segment [a, b] fixed in one frame, plus every point within `radius` of it.
//
// Capsules (franka_body_capsules):
//  - "tool": the endoscope shaft, flange origin to the tip at tool_length along flange z,
//    radius tool_radius (the tool the filter's tip row also guards);
//  - links 4-7: the self-collision capsules of frankaemika/franka_description
//    @ 032e7ee892eee227bf80899a0cefe4d07d9808bb : robots/common/franka_arm.xacro
//    (collision_capsule: a cylinder of `length` along the given axis, centred at xyz in the link
//    frame, with hemispherical caps of `radius`; safety_distance 0): link4 (0,0,0) r 0.06 l 0.12;
//    link5 (0,0,-0.26) r 0.06 l 0.10 and (0,0.08,-0.13) r 0.025 l 0.14; link6 (0,0,-0.03)
//    r 0.05 l 0.08; link7 (0,0,0.01) r 0.04 l 0.14 and (0.06,0,0.082) along x r 0.03 l 0.01,
//    the latter turned by the link's rpy (0 0 pi/4) as the xacro does. Link 7's first capsule
//    reaches 0.12 m along frame 7's z, past the flange (0.107): it covers the flange itself
//    (no hand is mounted: the endoscope replaces it). ASSUMPTION: these self-collision
//    volumes enclose the real links (they are what Franka's own self-collision check uses; no
//    better published geometry was found); links 1-3 are left out (they stay above/behind the
//    base, far from a workspace in front of the robot; add them here if a scene needs them).
#pragma once
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "safety/franka_model.hpp"

namespace fg {

struct BodyCapsule {
  std::string name;  // "tool", "link4", "link5a", ...
  int frame = 8;     // 1..8, see above
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();  // m, in `frame`
  double radius = 0.0;                                                       // m
};

// The capsules above, the tool first. Throws std::invalid_argument unless tool_length > 0 and
// tool_radius > 0 (finite).
std::vector<BodyCapsule> franka_body_capsules(double tool_length, double tool_radius);

// Frame poses at q: R[i] (columns = frame i's axes in the base frame) and origin o[i], i = 0..8.
struct FrankaFrames {
  std::array<Eigen::Matrix3d, 9> R;
  std::array<Eigen::Vector3d, 9> o;
  // A point given in frame f, in base coordinates.
  Eigen::Vector3d point(int f, const Eigen::Vector3d& local) const { return o[f] + R[f] * local; }
};

// Forward kinematics of the model's chain (its first 7 segments and the flange segment) at q
// (rad). Does not allocate.
void franka_frames(const FrankaModel& model, const Vector7d& q, FrankaFrames& out);

// Translational Jacobian (3x7, m/rad) of the point p (base coordinates) moving with frame f
// (1..8): column j = z_j x (p - o_j) for joints j <= min(f, 7), zero after.
Eigen::Matrix<double, 3, 7> point_jacobian(const FrankaFrames& fr, int f, const Eigen::Vector3d& p);

// (dJ/dt) dq of that point (m/s^2): its acceleration at ddq = 0 and joint velocity dq (rad/s).
Eigen::Vector3d point_bias_acceleration(const FrankaFrames& fr, int f, const Eigen::Vector3d& p,
                                        const Vector7d& dq);

// The velocities of the joint origins o_j (j = 1..7) at dq, from the joints before each: what
// point_bias_acceleration recomputes for every point. Kept per control step, several body rows
// share them (the overload below gives the same result, bit for bit).
struct FrankaOriginVelocities {
  std::array<Eigen::Vector3d, 8> vo;  // vo[j], j = 1..7 (vo[0] unused)
};
void franka_origin_velocities(const FrankaFrames& fr, const Vector7d& dq, FrankaOriginVelocities& out);
Eigen::Vector3d point_bias_acceleration(const FrankaFrames& fr, const FrankaOriginVelocities& fv, int f,
                                        const Eigen::Vector3d& p, const Vector7d& dq);

}  // namespace fg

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
//  - links 1-7, two capsules each ("link1a", "link1b", ... "link7b"), in frame i = the link's
//    own frame: fitted (fit_link_capsules.hpp, the program libsafety/linkmesh/fit_franka_links)
//    to franka_description 0.10.1's visual meshes (testdata/franka/meshes), so that every
//    vertex and every triangle of link i's mesh lies inside link i's two capsules, each corner
//    at least 0.1 mm inside. Link 7's mesh includes the flange disc (no hand is mounted: the
//    endoscope replaces it). Certified by libsafety/tests/links/franka_link_bodies_test.cpp.
//    The base (link 0) does not move and is not guarded.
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

// Force guidance of FG-HOCBF (section IV.A-B, eqs. 15-19, Remarks 2 and 3), one tracker for
// all super-ellipsoids of an envelope. Call update() once per control step, in time order.
//
// Per super-ellipsoid i, with the judgment set J_i = se_i.enlarged(0.5, 0.2) (eqs. 15, 16):
// - p1: the first reference sample with sigma_Ji(p_ref) <= 0 after one with sigma_Ji > 0
//   (the reference meets J_i). A reference that starts inside J_i never triggers it.
// - theta (eq. 17) = angle between the reference velocity v1 at p1 and S~, the column of R of
//   the shortest semi-axis. Guidance only when theta is not in (70, 110) degrees (Remark 2).
// - Desired direction (eq. 18), our reading: eta_i are the semi-axis lengths of J_i; i ranges
//   over the two axes other than S~ (moving along the normal is moving into the surface);
//   L_i = beta |(p1 - p0).R_i| / eta_i + (1 - beta) |v1_i| / sum_j |v1_j| (sum over those two
//   axes, v1 in local coordinates); the axis with the largest L_i is chosen, with the sign of
//   (p1 - p0).R_i (towards the nearer rim; the sign of v1_i if that is 0, + if both are 0).
// - F_a = eta_a (2 / (1 + exp(-tau t)) - 1) along that direction (eq. 19), t = time since p1;
//   active from p1 until the robot, having been inside J_i, is outside it again (p2,
//   sigma_Ji(p_robot) > 0), or is beside J_i beyond its rim along the chosen direction
//   (sign * q_axis >= eta_axis and |q_normal| <= eta_normal, q = local coordinates in J_i: a
//   robot lagging the reference may bypass J_i without ever entering it), or after
//   max_a_duration. Generated once per super-ellipsoid
//   (Remark 3).
// - F_b = eta_b (2 / (1 + exp(-tau t)) - 1) along the unit reference velocity at p2, t = time
//   since p2, for exactly b_duration (1 s, Remark 3).
// The returned force (N, base frame) is the sum over super-ellipsoids; the filter adds it to F_no.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "envelope/superellipsoid.hpp"

namespace fg {

struct GuidanceOptions {
  double shortest_gain = 0.5;   // judgment set: shortest semi-axis x (1 + 0.5)   (section IV.A)
  double other_gain = 0.2;      // the others x (1 + 0.2)
  double theta_low = 70.0;      // degrees: no guidance for theta in (theta_low, theta_high)
  double theta_high = 110.0;
  double beta = 0.5;            // eq. 18 weighting, in [0, 1]
  double eta_a = 40.0;          // N, bound of F_a (eq. 19)
  double eta_b = 40.0;          // N, bound of F_b
  double tau = 20.0;            // 1/s, growth rate (eq. 19)
  double b_duration = 1.0;      // s (Remark 3)
  double max_a_duration = 2.0;  // s, safety stop for F_a
};

// One guidance decision (a record per super-ellipsoid whose judgment set the reference met).
struct GuidanceEvent {
  int superellipsoid = -1;
  double theta_deg = 0.0;          // eq. 17
  bool guided = false;             // theta outside (70, 110)
  int axis = -1;                   // chosen local axis (0, 1, 2) of eq. 18
  double sign = 0.0;               // +1 / -1 along R_axis
  Eigen::Vector3d direction_a = Eigen::Vector3d::Zero();  // unit F_a direction (base frame)
  Eigen::Vector3d direction_b = Eigen::Vector3d::Zero();  // unit F_b direction
  Eigen::Vector3d p1 = Eigen::Vector3d::Zero(), p2 = Eigen::Vector3d::Zero();
  double L[3] = {0.0, 0.0, 0.0};   // eq. 18 scores (0 for the normal axis)
  double t1 = 0.0;                 // start of F_a (s)
  double t2 = -1.0;                // end of F_a = start of F_b (-1: not reached)
  double tb_end = -1.0;            // end of F_b (-1: not reached)
};

class ForceGuidance {
 public:
  // Throws std::invalid_argument for options out of range.
  ForceGuidance(const std::vector<SuperEllipsoid>& envelope, const GuidanceOptions& opt = {});
  // t in s; p_ref, v_ref: reference position (m) and velocity (m/s); p: the robot's tip (m).
  // Returns the guiding force F_a + F_b (N) to hold over the next period.
  Eigen::Vector3d update(double t, const Eigen::Vector3d& p_ref, const Eigen::Vector3d& v_ref,
                         const Eigen::Vector3d& p);
  const std::vector<GuidanceEvent>& events() const { return events_; }
  const std::vector<SuperEllipsoid>& judgment() const { return judge_; }

 private:
  enum class Phase { waiting, a, b, done };
  struct Track {
    Phase phase = Phase::waiting;
    bool prev_outside = false;
    bool seen_prev = false;
    bool robot_inside = false;
    int event = -1;
  };
  GuidanceOptions opt_;
  std::vector<SuperEllipsoid> env_, judge_;
  std::vector<Track> track_;
  std::vector<GuidanceEvent> events_;
};

// Eq. 18 alone (exposed for tests): the desired axis and sign for judgment set `judge`,
// intersection point p1 and reference velocity v1 there. Fills axis, sign, L, direction_a.
void guidance_direction(const SuperEllipsoid& judge, const Eigen::Vector3d& p1,
                        const Eigen::Vector3d& v1, double beta, GuidanceEvent& ev);

}  // namespace fg

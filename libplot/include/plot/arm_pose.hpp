// The arm at chosen rows of a safe trajectory: its body capsules and tool axes, computed by a
// kinematics function the caller supplies (libplot knows no robot; fg-plot passes libsafety's
// Franka forward kinematics), for the arm picture (plot_arm.hpp) and the endoscope's camera.
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "formats/trajectory_csv.hpp"

namespace fg {

// A capsule, base frame: the segment [a, b] (m) and every point within radius (m) of it.
struct Capsule {
  std::string name;
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

struct ArmPose {
  double t = 0;                                               // s, the row's t
  std::size_t row = 0;                                        // 0-based data row
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();              // tool tip from q (m, base frame)
  Eigen::Matrix3d tool_axes = Eigen::Matrix3d::Identity();    // columns: tool x, y, z; z = the shaft's
                                                              //   (the endoscope's viewing) axis
  std::vector<Capsule> bodies;                                // from q, in the kinematics' order
  double h_body_min = std::numeric_limits<double>::quiet_NaN();  // the row's h_body_min, if any
  int nearest_body = -1;                                      // the row's body column, if any
};

// Fills pose.tip, pose.tool_axes and pose.bodies from joint angles q (the row's q1..qN, rad).
using ArmKinematics = std::function<void(const std::vector<double>& q, ArmPose& pose)>;

// `frames` row indices spread evenly over n rows: round(i (n-1) / (frames-1)); one frame is the
// middle row. Throws std::invalid_argument for frames < 1 or n = 0.
std::vector<std::size_t> frame_rows(std::size_t n, int frames);

// The span of t (s) the frames are spread over: rows with from <= t <= to (default: all).
struct TimeWindow {
  double from = -std::numeric_limits<double>::infinity();
  double to = std::numeric_limits<double>::infinity();
};

// frame_rows over the rows of `safe` inside the window (first to last such row; t is column
// "t"). Throws InputError "<file>: no row with t in [from, to]" if none, std::invalid_argument
// for frames < 1 or from > to.
std::vector<std::size_t> frame_rows(const Table& safe, int frames, const TimeWindow& window, const std::string& file);

// Number of joint columns q1, q2, ... present in order (0 if there is no q1).
int joint_columns(const Table& safe);

// The arm at frame_rows(safe, frames, window) of a safe-trajectory table (t,x,y,z and q1..qN needed;
// h_body_min and body read when present). Checks the kinematics against the table: the tip from
// q must lie within tip_tolerance (m) of the row's x,y,z, else the tool (its length) is not the
// one the run used. Throws InputError "<file>: ..." for missing columns, no rows, non-finite
// values or a tip mismatch; std::invalid_argument for frames < 1 or an empty kinematics.
std::vector<ArmPose> arm_poses(const Table& safe, int frames, const ArmKinematics& kinematics,
                               const std::string& file, const TimeWindow& window = {},
                               double tip_tolerance = 1e-6);

// The tip path x,y,z of every row (m, base frame). Throws InputError "<file>: ..." for missing
// columns, no rows, a wrong field count or a coordinate outside the plotting range.
std::vector<Eigen::Vector3d> tip_path(const Table& safe, const std::string& file);

}  // namespace fg

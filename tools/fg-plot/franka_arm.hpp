// The Franka as fg-plot draws it: libsafety's forward kinematics and body capsules (the ones the
// filter guards, franka_bodies.hpp) behind libplot's ArmKinematics.
#pragma once
#include "plot/arm_pose.hpp"

namespace fg::plot_tool {

// Tool (endoscope) length and radius as fg-filter's --tool-length/--tool-radius (m, > 0).
ArmKinematics franka_kinematics(double tool_length, double tool_radius);

// fg-filter's defaults for them (libsafety's WholeBodyOptions).
double default_tool_length();
double default_tool_radius();

}  // namespace fg::plot_tool

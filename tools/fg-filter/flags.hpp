// fg-filter's flags: the Options struct CLI11 fills, and the checks and choice tables that turn it
// into the library's FilterOptions (main.cpp only runs the filter and writes its outputs).
#pragma once
#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "safety/filter.hpp"
#include "safety/robot.hpp"

namespace fg::filter_tool {

struct Flags {
  std::string envelope_path, input = "-", output = "-", report_path, timing_path, joint_path;
  std::string method = "fg-hocbf", robot_name = "franka", guidance_mode = "plan";
  std::string barrier = "radial", body_barrier = "radial", body_sliding = "on", tracking = "paper", guide_sign = "score", guide_end = "cleared";
  bool allow_unsafe = false, no_whole_body = false, no_joint_limits = false, no_retime = false;
  bool allow_unfinished = false;
  double mass = 1.0;         // point robot, kg
  double ramp_time = 0.5;    // Franka gain ramp, s
  double tool_length = FilterOptions{}.whole_body.tool_length;
  double tool_mass = FrankaModelOptions{}.tool_mass;
  std::vector<double> start_q;  // --q0
  FilterOptions opt;
};

void add_flags(CLI::App& app, Flags& f);
// Checks the flags (each bad one: InputError or std::invalid_argument naming it) and completes f.opt.
void check_flags(Flags& f);
// The robot --robot names ("--robot: expected point or franka, got 'x'" otherwise).
std::unique_ptr<Robot> make_robot(const Flags& f);

}  // namespace fg::filter_tool

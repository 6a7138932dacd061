// fg-plot's flags (one subcommand per picture) and the picture each subcommand draws from them
// (main.cpp parses, calls the one that was given, and writes the PNG and video).
#pragma once
#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "plot/arm_pose.hpp"
#include "placement.hpp"
#include "plot/plot_image.hpp"
#include "envelope/core/mesh.hpp"
#include "geometry/superellipsoid.hpp"

namespace fg::plot_tool {

struct Flags {
  std::string out = "-", cloud_path, env_path, mesh_path, ref_path, table_path, only_mesh, title;
  std::vector<std::string> safe_specs;
  std::string safe_path, video_path;
  cli::PlacementFlags place;  // --scale, --transform of --mesh
  double fov = 70.0, fps = 4.0, azimuth = -60.0, elevation = 30.0;
  double tool_length = 0.0, tool_radius = 0.0;  // set to fg-filter's defaults by add_flags
  TimeWindow window;                             // --from/--to
  int width = 0, height = 0, frames = 8, frame_w = 320, frame_h = 240;
  CLI::App *envelope = nullptr, *trajectories = nullptr, *sweep = nullptr, *endoscope = nullptr, *arm = nullptr;
  // section, targets, and arm's chosen view (inspect.cpp)
  CLI::App *section = nullptr, *targets = nullptr;
  std::string report_path;
  int target_id = 0;
  double at_t = 0.0, half_width = 0.03, stop_speed = 0.001, stop_time = 0.2;
  std::vector<double> normal, view, eye, look_at;
  bool linear = false;
};

void add_flags(CLI::App& app, Flags& f);

struct Picture {
  Image image;
  std::vector<std::string> inputs;  // files read ("" for a flag not given)
  std::optional<std::string> video; // endoscope --video: the encoded MJPG bytes
};

Picture envelope_picture(const Flags& f);
Picture trajectories_picture(const Flags& f);
Picture sweep_picture(const Flags& f);
Picture endoscope_picture(const Flags& f);
Picture arm_picture(const Flags& f);

// inspect.cpp: fg-plot section and targets, and arm's --view/--eye/--look-at/--mesh flags.
void add_inspect_flags(CLI::App& app, Flags& f);
void add_arm_view_flags(CLI::App* arm, Flags& f);
void arm_view(const Flags& f, double& azimuth, double& elevation);  // --view, --eye/--look-at
// pictures.cpp's checked inputs, shared with inspect.cpp.
MeshLoadOptions mesh_load_options_of(const Flags& f);
std::vector<SuperEllipsoid> checked_envelope_of(const std::string& path);
Picture section_picture(const Flags& f);
Picture targets_picture(const Flags& f);

}  // namespace fg::plot_tool

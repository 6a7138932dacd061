// fg-scene's flags: the blade or cascade, its placement, their ranges, and their resolution into
// the library's BladeSceneOptions.
#pragma once
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "common/placement.hpp"
#include "envelope/core/blade_scene.hpp"

namespace fg::scene_tool {

struct SceneFlags {
  BladeSceneOptions opt;
  std::string output = "-", format, naca, mesh_in;
  double twist_hub = 0, twist_tip = 0, lean = 0, sweep = 0;
  std::vector<double> position, rpy;
  cli::PlacementFlags place;
};

void add_scene_flags(CLI::App& app, SceneFlags& f);
// Every number finite and in the range make_blade_scene can build, refused by the option's name
// when parsed (exit 2).
void check_ranges(CLI::App& app);
// The scene's options from the flags: --naca, then what the ranges cannot say alone, angles in
// radians. Throws InputError.
void resolve(SceneFlags& f);

}  // namespace fg::scene_tool

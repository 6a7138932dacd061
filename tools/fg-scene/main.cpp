// fg-scene: parametric NACA 4-digit blade or cascade, watertight, in the Franka base frame.
#include <string>
#include <vector>

#include "common/cli.hpp"
#include "common/placement.hpp"
#include "envelope/core/blade_scene.hpp"
#include "envelope/core/mesh.hpp"
#include "envelope/core/placement.hpp"
#include "flags.hpp"
#include "formats/io.hpp"

int main(int argc, char** argv) {
  CLI::App app{"fg-scene: a parametric NACA 4-digit blade, or a cascade of N blades, as a closed "
               "outward-oriented mesh in the Franka base frame (span along z, chord along x, "
               "cascade along y before --rpy). Angles in degrees, lengths in metres. --mesh FILE instead places an "
               "existing mesh: read, --scale/--transform applied, written (e.g. the placed mesh as float32 STL).",
               "fg-scene"};
  fg::cli::Common common;
  fg::cli::add_common(app, common);
  fg::scene_tool::SceneFlags f;
  fg::scene_tool::add_scene_flags(app, f);
  fg::scene_tool::check_ranges(app);
  return fg::cli::run(app, argc, argv, [&] {
    fg::scene_tool::resolve(f);
    const fg::Placement p = fg::cli::placement_of(f.place);
    const fg::TriangleMesh mesh = f.mesh_in.empty() ? fg::place_mesh(fg::make_blade_scene(f.opt), p)
                                                    : fg::load_mesh(f.mesh_in, {p.scale, p.transform});
    if (f.format.empty() && (f.output.empty() || f.output == "-")) f.format = "stlb";
    fg::cli::debug(std::to_string(mesh.num_triangles()) + " triangles, volume " +
                   fg::cli::qty(fg::signed_volume(mesh), "m^3"));
    fg::save_mesh(mesh, f.output, f.format,
                  f.mesh_in.empty() ? std::vector<std::string>{} : std::vector<std::string>{f.mesh_in});
  });
}

// fg-scene: parametric NACA 4-digit blade or cascade, watertight, in the Franka base frame.
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "common/cli.hpp"
#include "common/placement.hpp"
#include "envelope/core/placement.hpp"
#include "envelope/core/blade_scene.hpp"
#include "envelope/core/mesh.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"

namespace {

double rad(double deg) { return deg * std::numbers::pi / 180.0; }

struct SceneFlags {
  fg::BladeSceneOptions opt;
  std::string output = "-", format, naca, mesh_in;
  double twist_hub = 0, twist_tip = 0, lean = 0, sweep = 0;
  std::vector<double> position, rpy;
  fg::cli::PlacementFlags place;
};

void add_scene_flags(CLI::App& app, SceneFlags& f) {
  fg::BladeOptions& b = f.opt.blade;
  app.add_option("-o,--output", f.output, "Output mesh (.stl .obj .ply .glb; default STL on stdout)");
  app.add_option("--format", f.format, "assimp export id: stlb, stl, obj, plyb, ply, glb2");
  app.add_option("--naca", f.naca, "NACA 4-digit code, e.g. 2410 (sets camber, position, thickness)");
  app.add_option("--chord", b.chord, "Chord at the hub (m)")->capture_default_str();
  app.add_option("--chord-tip", b.chord_tip, "Chord at the tip (m); default: no taper");
  app.add_option("--span", b.span, "Span (m)")->capture_default_str();
  app.add_option("--camber", b.camber, "Max camber, fraction of chord")->capture_default_str();
  app.add_option("--camber-pos", b.camber_pos, "Position of max camber, fraction of chord")->capture_default_str();
  app.add_option("--thickness", b.thickness, "Max thickness, fraction of chord")->capture_default_str();
  app.add_option("--twist-hub", f.twist_hub, "Section angle at the hub (deg)");
  app.add_option("--twist-tip", f.twist_tip, "Section angle at the tip (deg)");
  app.add_option("--lean", f.lean, "Stacking line tilt towards +y (deg)");
  app.add_option("--sweep", f.sweep, "Stacking line tilt towards +x (deg)");
  app.add_option("--stack", b.stack, "Chordwise fraction of the twist axis")->capture_default_str();
  app.add_option("--chord-points", b.chord_points, "Intervals per side of a section")->capture_default_str();
  app.add_option("--span-stations", b.span_stations, "Intervals along the span")->capture_default_str();
  app.add_option("--cascade", f.opt.count, "Number of blades")->capture_default_str();
  app.add_option("--pitch", f.opt.pitch, "Distance between stacking axes (m)")->capture_default_str();
  app.add_option("--gaps", f.opt.gaps, "Individual pitches, N-1 values (e.g. 0.2,0.1)")->delimiter(',');
  app.add_option("--position", f.position, "Hub stacking point of blade 0 (x,y,z m)")->delimiter(',')->expected(3);
  app.add_option("--rpy", f.rpy, "Scene orientation roll,pitch,yaw (deg, Rz*Ry*Rx)")->delimiter(',')->expected(3);
  fg::cli::add_placement_flags(app, f.place, "mesh (--mesh, or the generated scene)");
  app.add_option("--mesh", f.mesh_in, "Place this mesh file (- for stdin) instead of generating a blade");
}

// Every number finite and in the range make_blade_scene can build, refused by the option's name
// when parsed (exit 2): NaN, infinities, 2^64 and negative sizes never reach the library.
void check_ranges(CLI::App& app) {
  using fg::cli::in_range;
  using fg::cli::positive;
  const double L = fg::kMaxSceneSize;
  app.get_option("--chord")->check(positive(L));
  app.get_option("--chord-tip")->check(in_range(0, L));
  app.get_option("--span")->check(positive(L));
  app.get_option("--camber")->check(in_range(0, 0.1));
  app.get_option("--camber-pos")->check(in_range(0, 1));
  app.get_option("--thickness")->check(positive(0.4));
  app.get_option("--twist-hub")->check(in_range(-360, 360));
  app.get_option("--twist-tip")->check(in_range(-360, 360));
  app.get_option("--lean")->check(in_range(-80, 80));
  app.get_option("--sweep")->check(in_range(-80, 80));
  app.get_option("--stack")->check(in_range(-10, 10));
  app.get_option("--chord-points")->check(in_range(4, 100000));
  app.get_option("--span-stations")->check(in_range(1, 100000));
  app.get_option("--cascade")->check(in_range(1, 1000));
  app.get_option("--pitch")->check(in_range(-L, L));
  app.get_option("--gaps")->check(in_range(-L, L));
  app.get_option("--position")->check(in_range(-L, L));
  app.get_option("--rpy")->check(in_range(-360, 360));
}

// The scene's options from the flags: --naca, then what the ranges cannot say alone, angles in
// radians.
void resolve(SceneFlags& f) {
  fg::BladeOptions& b = f.opt.blade;
  if (!f.naca.empty()) {
    if (f.naca.size() != 4 || f.naca.find_first_not_of("0123456789") != std::string::npos)
      throw fg::InputError("--naca: expected 4 digits, got '" + f.naca + "'");
    b.camber = (f.naca[0] - '0') / 100.0;
    b.camber_pos = (f.naca[1] - '0') / 10.0;
    b.thickness = std::stoi(f.naca.substr(2)) / 100.0;
  }
  if (!(b.camber < 0.1)) throw fg::InputError("--camber: must be below 0.1, got " + fg::format_double(b.camber));
  if (b.camber > 0.0 && !(b.camber_pos > 0.0 && b.camber_pos < 1.0))
    throw fg::InputError("--camber-pos: must be in (0, 1) when the camber is above 0, got " + fg::format_double(b.camber_pos));
  b.twist_hub = rad(f.twist_hub);
  b.twist_tip = rad(f.twist_tip);
  b.lean = rad(f.lean);
  b.sweep = rad(f.sweep);
  if (!f.position.empty()) f.opt.position = {f.position[0], f.position[1], f.position[2]};
  if (!f.rpy.empty()) f.opt.rpy = {rad(f.rpy[0]), rad(f.rpy[1]), rad(f.rpy[2])};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fg-scene: a parametric NACA 4-digit blade, or a cascade of N blades, as a closed "
               "outward-oriented mesh in the Franka base frame (span along z, chord along x, "
               "cascade along y before --rpy). Angles in degrees, lengths in metres. --mesh FILE instead places an "
               "existing mesh: read, --scale/--transform applied, written (e.g. the placed mesh as float32 STL).",
               "fg-scene"};
  fg::cli::Common common;
  fg::cli::add_common(app, common);
  SceneFlags f;
  add_scene_flags(app, f);
  check_ranges(app);
  return fg::cli::run(app, argc, argv, [&] {
    resolve(f);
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

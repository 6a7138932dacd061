#include "flags.hpp"

#include <cmath>
#include <numbers>

#include "common/cli.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"

namespace fg::scene_tool {

namespace {
double rad(double deg) { return deg * std::numbers::pi / 180.0; }
}  // namespace

void add_scene_flags(CLI::App& app, SceneFlags& f) {
  BladeOptions& b = f.opt.blade;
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
  cli::add_placement_flags(app, f.place, "mesh (--mesh, or the generated scene)");
  app.add_option("--mesh", f.mesh_in, "Place this mesh file (- for stdin) instead of generating a blade");
}

// Every number finite and in the range make_blade_scene can build, refused by the option's name
// when parsed (exit 2): NaN, infinities, 2^64 and negative sizes never reach the library.
void check_ranges(CLI::App& app) {
  using cli::in_range;
  using cli::positive;
  const double L = kMaxSceneSize;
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
  BladeOptions& b = f.opt.blade;
  if (!f.naca.empty()) {
    if (f.naca.size() != 4 || f.naca.find_first_not_of("0123456789") != std::string::npos)
      throw InputError("--naca: expected 4 digits, got '" + f.naca + "'");
    b.camber = (f.naca[0] - '0') / 100.0;
    b.camber_pos = (f.naca[1] - '0') / 10.0;
    b.thickness = std::stoi(f.naca.substr(2)) / 100.0;
  }
  if (!(b.camber < 0.1)) throw InputError("--camber: must be below 0.1, got " + format_double(b.camber));
  if (b.camber > 0.0 && !(b.camber_pos > 0.0 && b.camber_pos < 1.0))
    throw InputError("--camber-pos: must be in (0, 1) when the camber is above 0, got " + format_double(b.camber_pos));
  b.twist_hub = rad(f.twist_hub);
  b.twist_tip = rad(f.twist_tip);
  b.lean = rad(f.lean);
  b.sweep = rad(f.sweep);
  if (!f.position.empty()) f.opt.position = {f.position[0], f.position[1], f.position[2]};
  if (!f.rpy.empty()) f.opt.rpy = {rad(f.rpy[0]), rad(f.rpy[1]), rad(f.rpy[2])};
}


}  // namespace fg::scene_tool

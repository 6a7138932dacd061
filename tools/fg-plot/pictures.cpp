#include "pictures.hpp"

#include <algorithm>
#include <cmath>

#include "cli.hpp"
#include "envelope/core/mesh.hpp"
#include "formats/envelope_json.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"
#include "formats/ply.hpp"
#include "formats/trajectory_csv.hpp"
#include "geometry/superellipsoid.hpp"
#include "franka_arm.hpp"
#include "plot/arm_pose.hpp"
#include "plot/plot_arm.hpp"
#include "plot/plot_endoscope.hpp"
#include "plot/plot_envelope.hpp"
#include "plot/plot_sweep.hpp"
#include "plot/plot_trajectories.hpp"
#include "plot/render_view.hpp"

namespace fg::plot_tool {

namespace {

// fg-plot's method styles (Fig. 7 and the sweep): the filter's three methods in fixed colours;
// any other name takes libplot's palette of the rest.
const MethodColors kMethodColors{{"fg-hocbf", Color{214, 39, 40}}, {"hocbf", Color{31, 119, 180}},
                                 {"apf", Color{44, 160, 44}}};

void add_size_flags(CLI::App* s, Flags& f) {
  s->add_option("-o,--output", f.out, "Output PNG (default stdout)");
  s->add_option("--width", f.width, "Picture width in pixels")->check(cli::in_range(0, 8192));
  s->add_option("--height", f.height, "Picture height in pixels")->check(cli::in_range(0, 8192));
  s->add_option("--title", f.title, "Picture title");
}

void add_tool_flags(CLI::App* s, Flags& f) {
  s->add_option("--tool-length", f.tool_length, "Franka: endoscope length, flange to tip, m (as fg-filter's)")
      ->capture_default_str()->check(cli::positive(10));
  s->add_option("--tool-radius", f.tool_radius, "Franka: endoscope shaft radius, m (as fg-filter's)")
      ->capture_default_str()->check(cli::positive(1));
  s->add_option("--from", f.window.from, "Spread the frames over rows with t >= this, s (default: first row)")
      ->check(cli::in_range(-kMaxPlotTime, kMaxPlotTime));
  s->add_option("--to", f.window.to, "... and t <= this, s (default: last row)")
      ->check(cli::in_range(-kMaxPlotTime, kMaxPlotTime));
}

void add_endoscope_flags(CLI::App& app, Flags& f) {
  CLI::App* endo = f.endoscope = app.add_subcommand(
      "endoscope", "Ray-cast frames from the tool tip along a safe trajectory: PNG strip, video");
  endo->add_option("--mesh", f.mesh_path, "Blade mesh")->required();
  cli::add_placement_flags(*endo, f.place, "mesh");
  endo->add_option("--envelope", f.env_path, "Envelope JSON (overlaid semi-transparently)");
  endo->add_option("--safe", f.safe_path,
                   "Safe trajectory CSV (t,x,y,z; with q1..q7 the camera looks along the tool axis, "
                   "else along the velocity)")->required();
  endo->add_option("--frames", f.frames, "Frames along the trajectory")->capture_default_str()
      ->check(cli::in_range(1, 256));
  endo->add_option("--frame-width", f.frame_w, "Frame width in pixels")->capture_default_str()
      ->check(cli::in_range(16, 4096));
  endo->add_option("--frame-height", f.frame_h, "Frame height in pixels")->capture_default_str()
      ->check(cli::in_range(16, 4096));
  endo->add_option("--fov", f.fov, "Horizontal field of view, degrees")->capture_default_str()
      ->check(cli::in_range(1, 179));
  endo->add_option("--video", f.video_path, "Also write an MJPG .avi of the frames (where OpenCV can)");
  endo->add_option("--fps", f.fps, "Video frame rate")->capture_default_str()->check(cli::positive(1000));
  add_tool_flags(endo, f);
  endo->add_option("-o,--output", f.out, "Output PNG strip (default stdout)");
  endo->add_option("--title", f.title, "Picture title");
}

void add_arm_flags(CLI::App& app, Flags& f) {
  CLI::App* arm = f.arm = app.add_subcommand(
      "arm", "The Franka's links 1-7 and endoscope as capsules at a few instants of a safe trajectory");
  arm->add_option("--envelope", f.env_path, "Envelope JSON");
  arm->add_option("--safe", f.safe_path, "fg-filter's Franka output CSV (t,x,y,z,...,q1..q7)")->required();
  arm->add_option("--frames", f.frames, "Instants along the trajectory, 1-12 (default 6)")->check(cli::in_range(1, 12));
  arm->add_option("--frame-width", f.frame_w, "Panel width in pixels (default 330)")->check(cli::in_range(120, 4096));
  arm->add_option("--frame-height", f.frame_h, "Panel height in pixels (default 260)")->check(cli::in_range(100, 4096));
  arm->add_option("--azimuth", f.azimuth, "Oblique view: azimuth from +x about +z, degrees")->capture_default_str()
      ->check(cli::in_range(-360, 360));
  arm->add_option("--elevation", f.elevation, "Oblique view: elevation above the xy plane, degrees")
      ->capture_default_str()->check(cli::in_range(-90, 90));
  add_tool_flags(arm, f);
  add_arm_view_flags(arm, f);
  arm->add_option("-o,--output", f.out, "Output PNG (default stdout)");
  arm->add_option("--title", f.title, "Picture title");
}

}  // namespace

void add_flags(CLI::App& app, Flags& f) {
  f.tool_length = default_tool_length();
  f.tool_radius = default_tool_radius();
  CLI::App* env = f.envelope =
      app.add_subcommand("envelope", "Clustered cloud and super-ellipsoid outlines: XY, XZ, YZ, oblique");
  env->add_option("--cloud", f.cloud_path, "Clustered PLY cloud (label property optional)")->required();
  env->add_option("--envelope", f.env_path, "Envelope JSON");
  env->add_option("--mesh", f.mesh_path, "Blade mesh drawn underneath");
  cli::add_placement_flags(*env, f.place, "mesh");
  add_size_flags(env, f);
  CLI::App* tra = f.trajectories =
      app.add_subcommand("trajectories", "Fig. 7: reference and safe trajectories, detour, tracking error");
  tra->add_option("--envelope", f.env_path, "Envelope JSON (obstacle outlines)");
  tra->add_option("--ref", f.ref_path, "Reference trajectory CSV (t,x,y,z)")->required();
  tra->add_option("--safe", f.safe_specs, "NAME=FILE safe trajectory CSV, repeatable")->required();
  tra->add_option("--stop-speed", f.stop_speed, "Mark where the tip is slower than this, m/s ...")
      ->capture_default_str()->check(cli::positive(10));
  tra->add_option("--stop-time", f.stop_time, "... for longer than this, s (0: no marks)")
      ->capture_default_str()->check(cli::in_range(0, kMaxPlotTime));
  add_size_flags(tra, f);
  CLI::App* swp = f.sweep =
      app.add_subcommand("sweep", "Fig. 6: total volume against K per envelope method (log axis)");
  swp->add_option("--table", f.table_path, "Envelope table CSV (mesh,method,k,total_volume,...)")->required();
  swp->add_option("--mesh", f.only_mesh, "Only this mesh (default: one panel per mesh)");
  add_size_flags(swp, f);
  add_endoscope_flags(app, f);
  add_arm_flags(app, f);
  add_inspect_flags(app, f);
}

namespace {

// --scale/--transform (common/placement.hpp), checked.
MeshLoadOptions mesh_load_options(const Flags& f) {
  const Placement p = cli::placement_of(f.place);
  return {p.scale, p.transform};
}

std::vector<SuperEllipsoid> load_envelope(const std::string& path) {
  if (path.empty()) return {};
  return superellipsoids_of(read_envelope(path));
}

// "--safe NAME=FILE" (or just FILE: the name is the file's stem).
void split_safe(const std::string& spec, std::string& name, std::string& file) {
  const auto eq = spec.find('=');
  file = eq == std::string::npos ? spec : spec.substr(eq + 1);
  if (eq != std::string::npos) {
    name = spec.substr(0, eq);
  } else {
    const auto slash = file.find_last_of('/');
    name = file.substr(slash == std::string::npos ? 0 : slash + 1);
    name = name.substr(0, name.find_last_of('.'));
  }
  if (name.empty() || file.empty()) throw InputError("--safe: expected NAME=FILE, got '" + spec + "'");
}

}  // namespace

MeshLoadOptions mesh_load_options_of(const Flags& f) { return mesh_load_options(f); }

Picture envelope_picture(const Flags& f) {
  Picture p;
  PlyReadOptions ro;
  ro.require_normals = false;
  const PointCloud cloud = read_ply(f.cloud_path, ro);
  const std::vector<SuperEllipsoid> ses = load_envelope(f.env_path);
  TriangleMesh mesh;
  if (!f.mesh_path.empty()) {
    mesh = load_mesh(f.mesh_path, mesh_load_options(f));
  }
  PlotEnvelopeOptions opt;
  if (f.width) opt.width = f.width;
  if (f.height) opt.height = f.height;
  if (!f.title.empty()) opt.title = f.title;
  p.image = plot_envelope(cloud, ses, f.mesh_path.empty() ? nullptr : &mesh, opt).image;
  p.inputs = {f.cloud_path, f.env_path, f.mesh_path};
  return p;
}

Picture trajectories_picture(const Flags& f) {
  Picture p;
  const Reference ref = read_reference(f.ref_path);
  std::vector<TrajectorySeries> safe;
  p.inputs = {f.ref_path, f.env_path};
  for (const std::string& spec : f.safe_specs) {
    std::string name, file;
    split_safe(spec, name, file);
    safe.push_back(series_from_table(read_csv(file, {"t", "x", "y", "z"}), name, ref,
                                         display_name(file)));
    p.inputs.push_back(file);
  }
  PlotTrajectoriesOptions opt;
  opt.method_colors = kMethodColors;
  opt.stop_speed = f.stop_speed;
  opt.stop_time = f.stop_time;
  if (f.width) opt.width = f.width;
  if (f.height) opt.height = f.height;
  if (!f.title.empty()) opt.title = f.title;
  const TrajectoryFigure fig = plot_trajectories(load_envelope(f.env_path), ref, safe, opt);
  for (std::size_t i = 0; i < safe.size(); ++i)
    cli::info(safe[i].name + ": detour length " + cli::qty(fig.detour[i], "m") + ", " +
              std::to_string(fig.stops[i].size()) + " stops");
  p.image = fig.image;
  return p;
}

Picture sweep_picture(const Flags& f) {
  Picture p;
  PlotSweepOptions opt;
  opt.method_colors = kMethodColors;
  opt.mesh = f.only_mesh;
  if (f.width) opt.width = f.width;
  if (f.height) opt.height = f.height;
  if (!f.title.empty()) opt.title = f.title;
  const std::vector<SweepRow> rows = read_sweep_table(f.table_path);
  if (!f.only_mesh.empty() && std::none_of(rows.begin(), rows.end(), [&](const SweepRow& r) { return r.mesh == f.only_mesh; }))
    throw InputError("--mesh: no rows for mesh '" + f.only_mesh + "'");
  p.image = plot_sweep(rows, opt).image;
  p.inputs = {f.table_path};
  return p;
}

static std::vector<SuperEllipsoid> checked_envelope(const std::string& path) {
  const std::vector<SuperEllipsoid> ses = load_envelope(path);
  for (std::size_t i = 0; i < ses.size(); ++i) {
    Eigen::Vector3d lo, hi;
    ses[i].aabb(lo, hi);
    check_plot_range({lo, hi}, "super-ellipsoid " + std::to_string(i) + " bounding box corner");
  }
  return ses;
}

std::vector<SuperEllipsoid> checked_envelope_of(const std::string& path) { return checked_envelope(path); }

Picture endoscope_picture(const Flags& f) {
  if (f.video_path == "-") throw InputError("--video: needs a file name (video cannot go to stdout)");
  if (!(f.window.from <= f.window.to)) throw InputError("--from: must not be after --to");
  Picture p;
  const TriangleMesh mesh = load_mesh(f.mesh_path, mesh_load_options(f));
  check_plot_range(mesh.vertices, display_name(f.mesh_path) + ": vertex");
  const std::vector<SuperEllipsoid> ses = checked_envelope(f.env_path);
  const Table safe = read_csv(f.safe_path, {"t", "x", "y", "z"});
  const EndoscopeShots shots = endoscope_shots(safe, f.frames, franka_kinematics(f.tool_length, f.tool_radius),
                                               display_name(f.safe_path), f.window);
  RenderViewOptions ro;
  ro.width = f.frame_w;
  ro.height = f.frame_h;
  ro.fov_deg = f.fov;
  EndoscopeStripOptions so;
  if (!f.title.empty()) so.title = f.title;
  if (shots.from_q) so.camera_note = "camera at the tip looking along the tool axis (from q)";
  cli::Progress bar("rendering", shots.shots.size());
  const EndoscopeFigure fig =
      plot_endoscope(mesh, ses, shots.shots, ro, so, [&](std::size_t k) { bar.update(k + 1); });
  bar.finish();
  cli::info("endoscope: " + std::to_string(fig.frames_showing_envelope()) + " of " + std::to_string(fig.frames.size()) +
            " frames show the envelope (camera " + (shots.from_q ? "along the tool axis" : "along the velocity") + ")");
  p.inputs = {f.mesh_path, f.env_path, f.safe_path};
  p.image = fig.image;
  if (!f.video_path.empty()) {
    p.video = encode_endoscope_video(fig.frames, f.fps);
    if (!p.video) cli::warn("--video: OpenCV cannot write MJPG video here; wrote only the strip");
  }
  return p;
}

Picture arm_picture(const Flags& f) {
  if (!(f.window.from <= f.window.to)) throw InputError("--from: must not be after --to");
  Picture p;
  const std::vector<SuperEllipsoid> ses = checked_envelope(f.env_path);
  const Table safe = read_csv(f.safe_path, {"t", "x", "y", "z"});
  const std::string name = display_name(f.safe_path);
  const int frames = f.arm->count("--frames") ? f.frames : 6;
  const std::vector<ArmPose> poses = arm_poses(safe, frames, franka_kinematics(f.tool_length, f.tool_radius), name, f.window);
  PlotArmOptions opt;
  if (f.arm->count("--frame-width")) opt.frame_width = f.frame_w;
  if (f.arm->count("--frame-height")) opt.frame_height = f.frame_h;
  opt.azimuth_deg = f.azimuth;
  opt.elevation_deg = f.elevation;
  arm_view(f, opt.azimuth_deg, opt.elevation_deg);
  if (!f.title.empty()) opt.title = f.title;
  TriangleMesh mesh;
  if (!f.mesh_path.empty()) {
    mesh = load_mesh(f.mesh_path, mesh_load_options(f));
    check_plot_range(mesh.vertices, display_name(f.mesh_path) + ": vertex");
  }
  p.image = plot_arm(ses, tip_path(safe, name), poses, opt, f.mesh_path.empty() ? nullptr : &mesh).image;
  p.inputs = {f.env_path, f.safe_path, f.mesh_path};
  return p;
}

}  // namespace fg::plot_tool

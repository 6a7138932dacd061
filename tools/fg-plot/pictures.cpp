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
#include "plot/plot_endoscope.hpp"
#include "plot/plot_envelope.hpp"
#include "plot/plot_sweep.hpp"
#include "plot/plot_trajectories.hpp"
#include "plot/render_view.hpp"

namespace fg::plot_tool {

void add_flags(CLI::App& app, Flags& f) {
  auto size_opts = [&](CLI::App* s) {
    s->add_option("-o,--output", f.out, "Output PNG (default stdout)");
    s->add_option("--width", f.width, "Picture width in pixels")
      ->check(cli::in_range(0, 8192));
    s->add_option("--height", f.height, "Picture height in pixels")
      ->check(cli::in_range(0, 8192));
    s->add_option("--title", f.title, "Picture title");
  };
  CLI::App* env = f.envelope =
      app.add_subcommand("envelope", "Clustered cloud and super-ellipsoid outlines: XY, XZ, YZ, oblique");
  env->add_option("--cloud", f.cloud_path, "Clustered PLY cloud (label property optional)")->required();
  env->add_option("--envelope", f.env_path, "Envelope JSON");
  env->add_option("--mesh", f.mesh_path, "Blade mesh drawn underneath");
  env->add_option("--scale", f.scale, "Mesh scale (e.g. 0.001 for millimetres)");
  size_opts(env);
  CLI::App* tra = f.trajectories =
      app.add_subcommand("trajectories", "Fig. 7: reference and safe trajectories, detour, tracking error");
  tra->add_option("--envelope", f.env_path, "Envelope JSON (obstacle outlines)");
  tra->add_option("--ref", f.ref_path, "Reference trajectory CSV (t,x,y,z)")->required();
  tra->add_option("--safe", f.safe_specs, "NAME=FILE safe trajectory CSV, repeatable")->required();
  size_opts(tra);
  CLI::App* swp = f.sweep =
      app.add_subcommand("sweep", "Fig. 6: total volume against K per envelope method (log axis)");
  swp->add_option("--table", f.table_path, "Envelope table CSV (mesh,method,k,total_volume,...)")->required();
  swp->add_option("--mesh", f.only_mesh, "Only this mesh (default: one panel per mesh)");
  size_opts(swp);
  CLI::App* endo = f.endoscope = app.add_subcommand(
      "endoscope", "Embree frames from the tool tip along a safe trajectory: PNG strip, video");
  endo->add_option("--mesh", f.mesh_path, "Blade mesh")->required();
  endo->add_option("--scale", f.scale, "Mesh scale (e.g. 0.001 for millimetres)");
  endo->add_option("--envelope", f.env_path, "Envelope JSON (overlaid semi-transparently)");
  endo->add_option("--safe", f.safe_path, "Safe trajectory CSV (t,x,y,z[,vx,vy,vz])")->required();
  endo->add_option("--frames", f.frames, "Frames along the trajectory")->capture_default_str()
      ->check(cli::in_range(1, 256));
  endo->add_option("--frame-width", f.frame_w, "Frame width in pixels")->capture_default_str()
      ->check(cli::in_range(16, 4096));
  endo->add_option("--frame-height", f.frame_h, "Frame height in pixels")->capture_default_str()
      ->check(cli::in_range(16, 4096));
  endo->add_option("--fov", f.fov, "Horizontal field of view, degrees")->capture_default_str()
      ->check(cli::in_range(1, 179));
  endo->add_option("--video", f.video_path, "Also write an MJPG .avi of the frames (where OpenCV can)");
  endo->add_option("--fps", f.fps, "Video frame rate")->capture_default_str()
      ->check(cli::positive(1000));
  endo->add_option("-o,--output", f.out, "Output PNG strip (default stdout)");
  endo->add_option("--title", f.title, "Picture title");

}

namespace {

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

Picture envelope_picture(const Flags& f) {
  Picture p;
  PlyReadOptions ro;
  ro.require_normals = false;
  const PointCloud cloud = read_ply(f.cloud_path, ro);
  const std::vector<SuperEllipsoid> ses = load_envelope(f.env_path);
  TriangleMesh mesh;
  if (!f.mesh_path.empty()) {
    MeshLoadOptions mo;
    mo.scale = f.scale;
    mesh = load_mesh(f.mesh_path, mo);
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
  if (f.width) opt.width = f.width;
  if (f.height) opt.height = f.height;
  if (!f.title.empty()) opt.title = f.title;
  const TrajectoryFigure fig = plot_trajectories(load_envelope(f.env_path), ref, safe, opt);
  for (std::size_t i = 0; i < safe.size(); ++i)
    cli::info(safe[i].name + ": detour length " + format_double(fig.detour[i]) + " m");
  p.image = fig.image;
  return p;
}

Picture sweep_picture(const Flags& f) {
  Picture p;
  PlotSweepOptions opt;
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

Picture endoscope_picture(const Flags& f) {
  Picture p;
  MeshLoadOptions mo;
  mo.scale = f.scale;
  const TriangleMesh mesh = load_mesh(f.mesh_path, mo);
  check_plot_range(mesh.vertices, display_name(f.mesh_path) + ": vertex");
  const std::vector<SuperEllipsoid> ses = load_envelope(f.env_path);
  for (std::size_t i = 0; i < ses.size(); ++i) {
    Eigen::Vector3d lo, hi;
    ses[i].aabb(lo, hi);
    check_plot_range({lo, hi}, "super-ellipsoid " + std::to_string(i) + " bounding box corner");
  }
  const auto samples =
      tip_samples(read_csv(f.safe_path, {"t", "x", "y", "z"}), f.frames, display_name(f.safe_path));
  RenderViewOptions ro;
  ro.width = f.frame_w;
  ro.height = f.frame_h;
  ro.fov_deg = f.fov;
  EndoscopeStripOptions so;
  for (std::size_t i = 0; i < ses.size(); ++i) {
    const Color c = cluster_color(static_cast<int>(i));
    ro.palette_rgb.insert(ro.palette_rgb.end(), {c.r, c.g, c.b});
    so.envelope_colors.push_back(c);
  }
  if (!f.title.empty()) so.title = f.title;
  std::vector<Image> views;
  std::vector<std::string> labels;
  cli::Progress bar("rendering", samples.size());
  for (const TipSample& s : samples) {
    const RenderedView v = render_view(mesh, ses, tip_camera(s.position, s.velocity), ro);
    views.push_back(Image{v.width, v.height, v.bgr});
    labels.push_back("t = " + format_double(std::round(s.t * 1000.0) / 1000.0) + " s");
    bar.update(views.size());
  }
  bar.finish();
  p.inputs = {f.mesh_path, f.env_path, f.safe_path};
  p.image = plot_endoscope_strip(views, labels, so).image;
  if (!f.video_path.empty()) {
    if (f.video_path == "-") throw InputError("--video: needs a file name (video cannot go to stdout)");
    p.video = encode_endoscope_video(views, f.fps);
    if (!p.video) cli::warn("--video: OpenCV cannot write MJPG video here; wrote only the strip");
  }
  return p;
}

}  // namespace fg::plot_tool

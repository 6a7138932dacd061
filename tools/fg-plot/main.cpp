// fg-plot: PNG pictures of envelopes, trajectories (Fig. 7) and envelope sweeps (Fig. 6).
#include <optional>
#include <string>
#include <vector>

#include "common/cli.hpp"
#include "envelope/core/mesh.hpp"
#include "plot/plot_endoscope.hpp"
#include "plot/plot_envelope.hpp"
#include "plot/plot_image.hpp"
#include "plot/plot_sweep.hpp"
#include "plot/plot_trajectories.hpp"
#include "plot/render_view.hpp"
#include "geometry/superellipsoid.hpp"
#include "formats/envelope_json.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"
#include "formats/ply.hpp"
#include "formats/trajectory_csv.hpp"

namespace {

std::vector<fg::SuperEllipsoid> load_envelope(const std::string& path) {
  if (path.empty()) return {};
  return fg::superellipsoids_of(fg::read_envelope(path));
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
  if (name.empty() || file.empty()) throw fg::InputError("--safe: expected NAME=FILE, got '" + spec + "'");
}


}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fg-plot: PNG pictures of envelopes, trajectories and envelope sweeps", "fg-plot"};
  fg::cli::Common common;
  fg::cli::add_common(app, common);
  app.require_subcommand(1);
  app.fallthrough();  // -q, --seed, ... also after the subcommand
  std::string out = "-", cloud_path, env_path, mesh_path, ref_path, table_path, only_mesh, title;
  std::vector<std::string> safe_specs;
  std::string safe_path, video_path;
  double scale = 1.0, fov = 70.0, fps = 4.0;
  int width = 0, height = 0, frames = 8, frame_w = 320, frame_h = 240;
  auto size_opts = [&](CLI::App* s) {
    s->add_option("-o,--output", out, "Output PNG (default stdout)");
    s->add_option("--width", width, "Picture width in pixels")
      ->check(fg::cli::in_range(0, 8192));
    s->add_option("--height", height, "Picture height in pixels")
      ->check(fg::cli::in_range(0, 8192));
    s->add_option("--title", title, "Picture title");
  };
  CLI::App* env =
      app.add_subcommand("envelope", "Clustered cloud and super-ellipsoid outlines: XY, XZ, YZ, oblique");
  env->add_option("--cloud", cloud_path, "Clustered PLY cloud (label property optional)")->required();
  env->add_option("--envelope", env_path, "Envelope JSON");
  env->add_option("--mesh", mesh_path, "Blade mesh drawn underneath");
  env->add_option("--scale", scale, "Mesh scale (e.g. 0.001 for millimetres)");
  size_opts(env);
  CLI::App* tra =
      app.add_subcommand("trajectories", "Fig. 7: reference and safe trajectories, detour, tracking error");
  tra->add_option("--envelope", env_path, "Envelope JSON (obstacle outlines)");
  tra->add_option("--ref", ref_path, "Reference trajectory CSV (t,x,y,z)")->required();
  tra->add_option("--safe", safe_specs, "NAME=FILE safe trajectory CSV, repeatable")->required();
  size_opts(tra);
  CLI::App* swp =
      app.add_subcommand("sweep", "Fig. 6: total volume against K per envelope method (log axis)");
  swp->add_option("--table", table_path, "Envelope table CSV (mesh,method,k,total_volume,...)")->required();
  swp->add_option("--mesh", only_mesh, "Only this mesh (default: one panel per mesh)");
  size_opts(swp);
  CLI::App* endo = app.add_subcommand(
      "endoscope", "Embree frames from the tool tip along a safe trajectory: PNG strip, video");
  endo->add_option("--mesh", mesh_path, "Blade mesh")->required();
  endo->add_option("--scale", scale, "Mesh scale (e.g. 0.001 for millimetres)");
  endo->add_option("--envelope", env_path, "Envelope JSON (overlaid semi-transparently)");
  endo->add_option("--safe", safe_path, "Safe trajectory CSV (t,x,y,z[,vx,vy,vz])")->required();
  endo->add_option("--frames", frames, "Frames along the trajectory")->capture_default_str()
      ->check(fg::cli::in_range(1, 256));
  endo->add_option("--frame-width", frame_w, "Frame width in pixels")->capture_default_str()
      ->check(fg::cli::in_range(16, 4096));
  endo->add_option("--frame-height", frame_h, "Frame height in pixels")->capture_default_str()
      ->check(fg::cli::in_range(16, 4096));
  endo->add_option("--fov", fov, "Horizontal field of view, degrees")->capture_default_str()
      ->check(fg::cli::in_range(1, 179));
  endo->add_option("--video", video_path, "Also write an MJPG .avi of the frames (where OpenCV can)");
  endo->add_option("--fps", fps, "Video frame rate")->capture_default_str()
      ->check(fg::cli::positive(1000));
  endo->add_option("-o,--output", out, "Output PNG strip (default stdout)");
  endo->add_option("--title", title, "Picture title");

  return fg::cli::run(app, argc, argv, [&] {
    if (width < 0 || height < 0) throw fg::InputError("--width/--height: must be positive");
    std::vector<std::string> inputs;
    fg::Image img;
    std::optional<std::string> video;
    if (*env) {
      fg::PlyReadOptions ro;
      ro.require_normals = false;
      const fg::PointCloud cloud = fg::read_ply(cloud_path, ro);
      const std::vector<fg::SuperEllipsoid> ses = load_envelope(env_path);
      fg::TriangleMesh mesh;
      if (!mesh_path.empty()) {
        fg::MeshLoadOptions mo;
        mo.scale = scale;
        mesh = fg::load_mesh(mesh_path, mo);
      }
      fg::PlotEnvelopeOptions opt;
      if (width) opt.width = width;
      if (height) opt.height = height;
      if (!title.empty()) opt.title = title;
      img = fg::plot_envelope(cloud, ses, mesh_path.empty() ? nullptr : &mesh, opt).image;
      inputs = {cloud_path, env_path, mesh_path};
    } else if (*tra) {
      const fg::Reference ref = fg::read_reference(ref_path);
      std::vector<fg::TrajectorySeries> safe;
      inputs = {ref_path, env_path};
      for (const std::string& spec : safe_specs) {
        std::string name, file;
        split_safe(spec, name, file);
        safe.push_back(fg::series_from_table(fg::read_csv(file, {"t", "x", "y", "z"}), name, ref,
                                             fg::display_name(file)));
        inputs.push_back(file);
      }
      fg::PlotTrajectoriesOptions opt;
      if (width) opt.width = width;
      if (height) opt.height = height;
      if (!title.empty()) opt.title = title;
      const fg::TrajectoryFigure fig = fg::plot_trajectories(load_envelope(env_path), ref, safe, opt);
      for (std::size_t i = 0; i < safe.size(); ++i)
        fg::cli::info(safe[i].name + ": detour length " + fg::format_double(fig.detour[i]) + " m");
      img = fig.image;
    } else if (*swp) {
      fg::PlotSweepOptions opt;
      opt.mesh = only_mesh;
      if (width) opt.width = width;
      if (height) opt.height = height;
      if (!title.empty()) opt.title = title;
      img = fg::plot_sweep(fg::read_sweep_table(table_path), opt).image;
      inputs = {table_path};
    } else if (*endo) {
      fg::MeshLoadOptions mo;
      mo.scale = scale;
      const fg::TriangleMesh mesh = fg::load_mesh(mesh_path, mo);
      fg::check_plot_range(mesh.vertices, fg::display_name(mesh_path) + ": vertex");
      const std::vector<fg::SuperEllipsoid> ses = load_envelope(env_path);
      for (std::size_t i = 0; i < ses.size(); ++i) {
        Eigen::Vector3d lo, hi;
        ses[i].aabb(lo, hi);
        fg::check_plot_range({lo, hi}, "super-ellipsoid " + std::to_string(i) + " bounding box corner");
      }
      const auto samples =
          fg::tip_samples(fg::read_csv(safe_path, {"t", "x", "y", "z"}), frames, fg::display_name(safe_path));
      fg::RenderViewOptions ro;
      ro.width = frame_w;
      ro.height = frame_h;
      ro.fov_deg = fov;
      fg::EndoscopeStripOptions so;
      for (std::size_t i = 0; i < ses.size(); ++i) {
        const fg::Color c = fg::cluster_color(static_cast<int>(i));
        ro.palette_rgb.insert(ro.palette_rgb.end(), {c.r, c.g, c.b});
        so.envelope_colors.push_back(c);
      }
      if (!title.empty()) so.title = title;
      std::vector<fg::Image> views;
      std::vector<std::string> labels;
      fg::cli::Progress bar("rendering", samples.size());
      for (const fg::TipSample& s : samples) {
        const fg::RenderedView v = fg::render_view(mesh, ses, fg::tip_camera(s.position, s.velocity), ro);
        views.push_back(fg::Image{v.width, v.height, v.bgr});
        labels.push_back("t = " + fg::format_double(std::round(s.t * 1000.0) / 1000.0) + " s");
        bar.update(views.size());
      }
      bar.finish();
      inputs = {mesh_path, env_path, safe_path};
      img = fg::plot_endoscope_strip(views, labels, so).image;
      if (!video_path.empty()) {
        if (video_path == "-") throw fg::InputError("--video: needs a file name (video cannot go to stdout)");
        video = fg::encode_endoscope_video(views, fps);
        if (!video) fg::cli::warn("--video: OpenCV cannot write MJPG video here; wrote only the strip");
      }
    }
    std::erase_if(inputs, [](const std::string& s) { return s.empty(); });  // not given ("-" is stdin)
    const std::string png = fg::encode_png(img);
    fg::OutputSet outputs(inputs);
    outputs.add(out, [&](std::ostream& o) { o.write(png.data(), static_cast<std::streamsize>(png.size())); });
    if (video)
      outputs.add(video_path, [&](std::ostream& o) { o.write(video->data(), static_cast<std::streamsize>(video->size())); });
    outputs.commit();
  });
}

// fg-sample: mesh (or raw PLY cloud) to a PLY point cloud with outward unit normals.
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "common/cli.hpp"
#include "envelope/sample/mesh_cloud.hpp"
#include "envelope/sample/sample_surface.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"
#include "formats/ply.hpp"

int main(int argc, char** argv) {
  CLI::App app{"fg-sample: sample a mesh into a PLY point cloud with outward normals.\n"
               "Default is cover mode (barycentric grid with a cover radius); --points N for "
               "uniform random points, --spacing H for blue noise, --mesh-vertices for the mesh's own "
               "vertices carrying its triangles (exact enclosure in fg-fit). A PLY without faces is a "
               "raw cloud: its normals are estimated (k-nearest-neighbour PCA).",
               "fg-sample"};
  fg::cli::Common common;
  fg::cli::add_common(app, common);
  std::string input = "-", output = "-";
  double scale = 1.0, spacing = 0.0, cover_spacing = 0.0;
  long long points = 0;
  std::vector<double> transform;
  bool smooth = false, ascii = false, use_float = false, mesh_vertices = false;
  double max_edge = 0.0;
  int knn = 16;
  app.add_option("input", input, "Mesh file (STL, OBJ, PLY, OFF, glTF, ...) or - for stdin");
  app.add_option("-o,--output", output, "Output PLY (default stdout)");
  app.add_option("--scale", scale, "Multiply coordinates (e.g. 0.001 for millimetres)")
      ->check(fg::cli::positive(1e6));
  app.add_option("--transform", transform, "Rigid transform after scaling: 16 or 12 numbers, row-major")
      ->expected(12, 16);
  auto* o_points = app.add_option("--points", points, "Uniform random sampling: exactly N points")
      ->check(fg::cli::in_range(1, static_cast<double>(fg::kMaxPlyVertices)));  // what a PLY reader takes back
  auto* o_spacing = app.add_option("--spacing", spacing, "Blue-noise sampling with this minimum spacing (m)");
  app.add_option("--cover-spacing", cover_spacing, "Cover mode sub-triangle edge h (m); default sqrt(area/20000)");
  app.add_flag("--smooth-normals", smooth, "Interpolated area-weighted vertex normals (random modes)");
  app.add_option("--knn", knn, "Raw clouds: neighbours for normal estimation")->capture_default_str()
      ->check(fg::cli::in_range(3, 1000));
  app.add_flag("--ascii", ascii, "Write ASCII PLY (default binary little-endian)");
  app.add_flag("--float", use_float, "Write float instead of double");
  auto* o_mesh = app.add_flag("--mesh-vertices", mesh_vertices,
                              "Mesh mode: welded vertices with angle-weighted outward normals, plus the "
                              "triangles as PLY faces (fg-fit encloses every triangle exactly; no cover radius)");
  auto* o_max_edge = app.add_option("--max-edge", max_edge,
                                    "Mesh mode: midpoint-split triangles until no edge is longer (m); 0 = off");
  o_points->excludes(o_spacing);
  o_mesh->excludes(o_points)->excludes(o_spacing);
  o_max_edge->needs(o_mesh);

  return fg::cli::run(app, argc, argv, [&] {
    const std::string name = fg::display_name(input);
    fg::SurfaceSampleOptions opt;
    opt.load.scale = scale;
    if (!transform.empty()) {
      if (transform.size() != 12 && transform.size() != 16)
        throw fg::InputError("--transform: expected 12 or 16 numbers, got " + std::to_string(transform.size()));
      for (std::size_t i = 0; i < transform.size(); ++i) opt.load.transform(i / 4, i % 4) = transform[i];
    }
    if (*o_points) {
      if (points <= 0) throw fg::InputError("--points: must be positive, got " + std::to_string(points));
      opt.sample.mode = fg::SampleMode::uniform;
      opt.sample.points = static_cast<std::size_t>(points);
    } else if (*o_spacing) {
      if (!(std::isfinite(spacing) && spacing > 0.0))
        throw fg::InputError("--spacing: must be a positive number, got " + fg::format_double(spacing));
      opt.sample.mode = fg::SampleMode::blue_noise;
      opt.sample.spacing = spacing;
    }
    if (!(std::isfinite(cover_spacing) && cover_spacing >= 0.0))
      throw fg::InputError("--cover-spacing: must be a positive number, got " + fg::format_double(cover_spacing));
    opt.sample.cover_spacing = cover_spacing;
    opt.sample.smooth_normals = smooth;
    opt.sample.seed = common.seed;
    opt.normals.knn = knn;
    std::unique_ptr<fg::cli::Progress> bar;
    if (fg::cli::progress_enabled()) {
      bar = std::make_unique<fg::cli::Progress>("sampling", 1000);
      opt.sample.progress = bar->callback();
    }
    fg::PlyWriteOptions w;
    if (ascii) w.encoding = fg::PlyEncoding::ascii;
    if (use_float) w.scalar = fg::PlyScalar::float32;
    if (mesh_vertices) {
      if (cover_spacing != 0.0 || smooth) throw fg::InputError("--mesh-vertices: --cover-spacing and --smooth-normals do not apply");
      if (!(std::isfinite(max_edge) && max_edge >= 0.0))
        throw fg::InputError("--max-edge: must be a positive number (or 0 for off), got " + fg::format_double(max_edge));
      fg::MeshCloudOptions mo;
      mo.max_edge = max_edge;
      std::vector<std::string> warnings;
      const fg::MeshCloudResult mc = fg::mesh_cloud_from_file(input, opt.load, mo, &warnings);
      for (const auto& m : warnings) fg::cli::warn(m);
      if (mc.triangles_flipped > 0)
        fg::cli::info(name + ": reoriented " + std::to_string(mc.triangles_flipped) + " triangles outward");
      fg::cli::debug(name + ": " + std::to_string(mc.cloud.size()) + " vertices, " +
                     std::to_string(mc.cloud.faces.size()) + " faces");
      fg::write_ply(output, mc.cloud, w, {input});
      return;
    }
    const fg::SurfaceSampleResult res = fg::sample_surface(input, opt);
    if (bar) bar->finish();
    for (const auto& w : res.warnings) fg::cli::warn(w);
    if (res.triangles_flipped > 0)
      fg::cli::info(name + ": reoriented " + std::to_string(res.triangles_flipped) + " triangles outward");
    fg::cli::debug(name + ": " + std::to_string(res.cloud.size()) + " points" +
                   (res.cover_radius > 0 ? ", cover radius " + fg::format_double(res.cover_radius) : ""));
    fg::write_ply(output, res.cloud, w, {input});
  });
}

#include "flags.hpp"

#include <cmath>

#include "cli.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"
#include "formats/ply.hpp"

namespace fg::sample_tool {

void add_flags(CLI::App& app, Flags& f) {
  app.add_option("input", f.input, "Mesh file (STL, OBJ, PLY, OFF, glTF, ...) or - for stdin");
  app.add_option("-o,--output", f.output, "Output PLY (default stdout)");
  app.add_option("--scale", f.scale, "Multiply coordinates (e.g. 0.001 for millimetres)")
      ->check(cli::positive(1e6));
  app.add_option("--transform", f.transform, "Rigid transform after scaling: 16 or 12 numbers, row-major")
      ->expected(12, 16);
  f.o_points = app.add_option("--points", f.points, "Uniform random sampling: exactly N points")
      ->check(cli::in_range(1, static_cast<double>(kMaxPlyVertices)));  // what a PLY reader takes back
  f.o_spacing = app.add_option("--spacing", f.spacing, "Blue-noise sampling with this minimum spacing (m)");
  app.add_option("--cover-spacing", f.cover_spacing, "Cover mode sub-triangle edge h (m); default sqrt(area/20000)");
  app.add_flag("--smooth-normals", f.smooth, "Interpolated area-weighted vertex normals (random modes)");
  app.add_option("--knn", f.knn, "Raw clouds: neighbours for normal estimation")->capture_default_str()
      ->check(cli::in_range(3, 1000));
  app.add_flag("--ascii", f.ascii, "Write ASCII PLY (default binary little-endian)");
  app.add_flag("--float", f.use_float, "Write float instead of double");
  auto* o_mesh = app.add_flag("--mesh-vertices", f.mesh_vertices,
                              "Mesh mode: welded vertices with angle-weighted outward normals, plus the "
                              "triangles as PLY faces (fg-fit encloses every triangle exactly; no cover radius)");
  auto* o_max_edge = app.add_option("--max-edge", f.max_edge,
                                    "Mesh mode: midpoint-split triangles until no edge is longer (m); 0 = off");
  f.o_points->excludes(f.o_spacing);
  o_mesh->excludes(f.o_points)->excludes(f.o_spacing);
  o_max_edge->needs(o_mesh);
}

SurfaceSampleOptions sample_options(const Flags& f, std::uint64_t seed) {
  SurfaceSampleOptions opt;
  opt.load.scale = f.scale;
  if (!f.transform.empty()) {
    if (f.transform.size() != 12 && f.transform.size() != 16)
      throw InputError("--transform: expected 12 or 16 numbers, got " + std::to_string(f.transform.size()));
    for (std::size_t i = 0; i < f.transform.size(); ++i) opt.load.transform(i / 4, i % 4) = f.transform[i];
  }
  if (*f.o_points) {
    if (f.points <= 0) throw InputError("--points: must be positive, got " + std::to_string(f.points));
    opt.sample.mode = SampleMode::uniform;
    opt.sample.points = static_cast<std::size_t>(f.points);
  } else if (*f.o_spacing) {
    if (!(std::isfinite(f.spacing) && f.spacing > 0.0))
      throw InputError("--spacing: must be a positive number, got " + format_double(f.spacing));
    opt.sample.mode = SampleMode::blue_noise;
    opt.sample.spacing = f.spacing;
  }
  if (!(std::isfinite(f.cover_spacing) && f.cover_spacing >= 0.0))
    throw InputError("--cover-spacing: must be a positive number, got " + format_double(f.cover_spacing));
  opt.sample.cover_spacing = f.cover_spacing;
  opt.sample.smooth_normals = f.smooth;
  opt.sample.seed = seed;
  opt.normals.knn = f.knn;
  return opt;
}

}  // namespace fg::sample_tool

#include "flags.hpp"

#include <cmath>

#include "cli.hpp"
#include "placement.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"
#include "formats/ply.hpp"

namespace fg::sample_tool {
namespace {
// --spacing, --cover-spacing, --max-edge: lengths beyond a kilometre describe no mesh these tools
// read (coordinates are bounded by 1e6 m; 2^64 was accepted and sampled nothing).
constexpr double kMaxSampleLength = 1e3;
}  // namespace

void add_flags(CLI::App& app, Flags& f) {
  app.add_option("input", f.input, "Mesh file (STL, OBJ, PLY, OFF, glTF, ...) or - for stdin");
  app.add_option("-o,--output", f.output, "Output PLY (default stdout)");
  cli::add_placement_flags(app, f.place, "mesh");
  f.o_points = app.add_option("--points", f.points, "Uniform random sampling: exactly N points")
      ->check(cli::in_range(1, static_cast<double>(kMaxPlyVertices)));  // what a PLY reader takes back
  f.o_spacing = app.add_option("--spacing", f.spacing, "Blue-noise sampling with this minimum spacing, m");
  f.o_cover_spacing = app.add_option("--cover-spacing", f.cover_spacing,
                                     "Cover mode: sub-triangle edge h, m (default sqrt(area / 20000)); implies --cover");
  auto* o_cover = app.add_flag("--cover", f.cover,
                               "Cover mode: a barycentric grid on every triangle, each point enclosed by fg-fit with a "
                               "hexagon of the cover radius");
  app.add_flag("--smooth-normals", f.smooth, "Interpolated area-weighted vertex normals (--points, --spacing)");
  app.add_option("--knn", f.knn, "Raw clouds: neighbours for normal estimation")->capture_default_str()
      ->check(cli::in_range(3, 1000));
  app.add_flag("--ascii", f.ascii, "Write ASCII PLY (default binary little-endian)");
  app.add_flag("--float", f.use_float, "Write float instead of double");
  auto* o_mesh = app.add_flag("--mesh-vertices", f.mesh_vertices,
                              "Mesh mode without splitting (unless --max-edge): welded vertices with angle-weighted "
                              "outward normals, plus the triangles as PLY faces; a PLY without faces is an error");
  f.o_max_edge = app.add_option("--max-edge", f.max_edge,
                                "Mesh mode: split triangles at edge midpoints until no edge is longer, m (0: off); default "
                                "0.02 x the mesh's bounding-box diagonal, or 0 with --mesh-vertices");
  f.o_points->excludes(f.o_spacing);
  for (CLI::Option* o : {f.o_points, f.o_spacing, o_cover, f.o_cover_spacing}) o_mesh->excludes(o), f.o_max_edge->excludes(o);
  o_cover->excludes(f.o_points)->excludes(f.o_spacing);
  f.o_cover_spacing->excludes(f.o_points)->excludes(f.o_spacing);
}

SurfaceSampleOptions sample_options(const Flags& f, std::uint64_t seed) {
  SurfaceSampleOptions opt;
  const Placement place = cli::placement_of(f.place);
  opt.load.scale = place.scale;
  opt.load.transform = place.transform;
  if (*f.o_points) {
    if (f.points <= 0) throw InputError("--points: must be positive, got " + std::to_string(f.points));
    opt.sample.mode = SampleMode::uniform;
    opt.sample.points = static_cast<std::size_t>(f.points);
  } else if (*f.o_spacing) {
    if (!(std::isfinite(f.spacing) && f.spacing > 0.0))
      throw InputError("--spacing: must be a positive number, got " + format_double(f.spacing));
    if (f.spacing > kMaxSampleLength)
      throw InputError("--spacing: must be at most " + format_double(kMaxSampleLength) + " m, got " + format_double(f.spacing));
    opt.sample.mode = SampleMode::blue_noise;
    opt.sample.spacing = f.spacing;
  }
  opt.mesh_cloud = !*f.o_points && !*f.o_spacing && !f.cover && !*f.o_cover_spacing;  // the default
  if (f.smooth && opt.mesh_cloud)
    throw InputError("--smooth-normals: applies to --points and --spacing only (mesh mode keeps the mesh's normals)");
  if (opt.mesh_cloud) {
    if (!(std::isfinite(f.max_edge) && f.max_edge >= 0.0))
      throw InputError("--max-edge: must be a positive number (or 0 for off), got " + format_double(f.max_edge));
    if (f.max_edge > kMaxSampleLength)
      throw InputError("--max-edge: must be at most " + format_double(kMaxSampleLength) + " m, got " + format_double(f.max_edge));
    opt.mesh.max_edge = f.max_edge;
    // An explicit --mesh-vertices means the mesh as it is (no splitting unless --max-edge).
    opt.mesh.max_edge_fraction = *f.o_max_edge || f.mesh_vertices ? 0.0 : kDefaultMaxEdgeFraction;
  }
  if (!(std::isfinite(f.cover_spacing) && f.cover_spacing >= 0.0))
    throw InputError("--cover-spacing: must be a positive number, got " + format_double(f.cover_spacing));
  if (f.cover_spacing > kMaxSampleLength)
    throw InputError("--cover-spacing: must be at most " + format_double(kMaxSampleLength) + " m, got " +
                     format_double(f.cover_spacing));
  opt.sample.cover_spacing = f.cover_spacing;
  opt.sample.smooth_normals = f.smooth;
  opt.sample.seed = seed;
  opt.normals.knn = f.knn;
  return opt;
}

}  // namespace fg::sample_tool

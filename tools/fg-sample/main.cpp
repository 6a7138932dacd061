// fg-sample: mesh (or raw PLY cloud) to a PLY point cloud with outward unit normals.
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "common/cli.hpp"
#include "flags.hpp"
#include "envelope/sample/mesh_cloud.hpp"
#include "envelope/sample/sample_surface.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"
#include "formats/mesh_source.hpp"
#include "formats/ply.hpp"

namespace {
void report(const std::string& name, const std::vector<std::string>& warnings, std::size_t flipped) {
  for (const auto& m : warnings) fg::cli::warn(m);
  if (flipped > 0) fg::cli::info(name + ": reoriented " + std::to_string(flipped) + " triangles outward");
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fg-sample: a mesh into a PLY point cloud with outward normals.\n"
               "Default for a mesh: its own welded vertices carrying its triangles as PLY faces, split to "
               "--max-edge (fg-fit then encloses every triangle exactly). --cover for cover mode (a barycentric "
               "grid with a cover radius, also enclosed exactly), --points N for uniform random points, --spacing H "
               "for blue noise (these two: the envelope encloses the points only). A PLY without faces is a raw "
               "cloud: its normals are estimated (k-nearest-neighbour PCA).",
               "fg-sample"};
  fg::cli::Common common;
  fg::cli::add_common(app, common);
  fg::cli::add_seed(app, common);
  fg::sample_tool::Flags f;
  fg::sample_tool::add_flags(app, f);
  return fg::cli::run(app, argc, argv, [&] {
    const std::string name = fg::display_name(f.input);
    fg::SurfaceSampleOptions opt = fg::sample_tool::sample_options(f, common.seed);
    std::unique_ptr<fg::cli::Progress> bar;
    if (fg::cli::progress_enabled()) {
      bar = std::make_unique<fg::cli::Progress>("sampling", 1000);
      opt.sample.progress = bar->callback();
    }
    fg::PlyWriteOptions w;
    if (f.ascii) w.encoding = fg::PlyEncoding::ascii;
    if (f.use_float) w.scalar = fg::PlyScalar::float32;
    // The source record (formats/mesh_source.hpp): the file's digest (not for stdin, read once by the sampler).
    const bool stdio = f.input.empty() || f.input == "-";
    const std::string source = fg::source_comment(fg::cli::mesh_source(
        f.input, stdio ? std::string() : fg::read_all(f.input), {opt.load.scale, opt.load.transform}));
    if (f.mesh_vertices) {  // explicit: a triangle mesh is required
      std::vector<std::string> warnings;
      const fg::MeshCloudResult mc = fg::mesh_cloud_from_file(f.input, opt.load, opt.mesh, &warnings);
      report(name, warnings, mc.triangles_flipped);
      fg::cli::debug(name + ": " + std::to_string(mc.cloud.size()) + " vertices, " +
                     std::to_string(mc.cloud.faces.size()) + " faces");
      fg::PointCloud cloud = mc.cloud;
      cloud.comments.insert(cloud.comments.begin(), source);
      return fg::write_ply(f.output, cloud, w, {f.input});
    }
    fg::SurfaceSampleResult res = fg::sample_surface(f.input, opt);
    res.cloud.comments.insert(res.cloud.comments.begin(), source);
    if (bar) bar->finish();
    report(name, res.warnings, res.triangles_flipped);
    fg::cli::debug(name + ": " + std::to_string(res.cloud.size()) + " points" +
                   (res.cover_radius > 0 ? ", cover radius " + fg::cli::qty(res.cover_radius, "m") : "") +
                   (res.mesh_cloud ? ", " + std::to_string(res.cloud.faces.size()) + " faces" : ""));
    fg::write_ply(f.output, res.cloud, w, {f.input});
  });
}

// fg-verify: is the whole blade inside the envelope, how large is the envelope, and how much of
// each passage stays free? `fg-verify query`: distances and passage centrelines (library:
// envelope/verify/verify_envelope.hpp, distance_query.hpp, passages.hpp).
#include <chrono>
#include <string>
#include "common/cli.hpp"
#include "common/placement.hpp"
#include "inputs.hpp"
#include "query.hpp"
#include "summary.hpp"
#include "envelope/core/mesh.hpp"
#include "geometry/tessellate.hpp"
#include "envelope/verify/verify_envelope.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"

int main(int argc, char** argv) {
  CLI::App app{"fg-verify: check an envelope against the blade mesh: coverage (certified and sampled, to the mesh file's "
               "own precision), union volume, free gap per passage between neighbouring blades and clearance. JSON report "
               "on stdout (or -r FILE), one summary line on stderr. Exit 1 when a --require-* check fails. `fg-verify "
               "query ...`: distances from points and segments, and passage centrelines (JSON).", "fg-verify"};
  fg::cli::Common common;  // --seed, -q, -v, --progress, --version
  fg::cli::add_common(app, common);
  fg::cli::add_seed(app, common);
  std::string mesh_path, env_path, report = "-", timing, export_path;
  double require_coverage = -1.0, require_clearance = -1.0, spacing = 0.0;
  int export_level = 4, resolution = 256;
  bool exact_input = false;
  fg::cli::PlacementFlags place;  // --scale, --transform
  app.add_option("--mesh", mesh_path, "Blade mesh (STL, OBJ, PLY, ...)")->required();
  app.add_option("--envelope", env_path, "Envelope JSON, or - for stdin")->required();
  app.add_option("-r,--report", report, "Report JSON (default stdout; also query's output)");
  fg::cli::add_placement_flags(app, place, "mesh");
  app.add_option("--timing", timing, "Write the run time here instead of into the report (report stays byte-identical)");
  app.add_option("--require-coverage", require_coverage, "Exit 1 if the covered area fraction is below this (1.0: nothing may be outside)")
      ->check(fg::cli::in_range(0, 1));
  app.add_option("--require-clearance", require_clearance, "Exit 1 if two blades' super-ellipsoids come closer than this (m)")
      ->check(fg::cli::in_range(0, 1e3));
  app.add_flag("--exact-input", exact_input, "Coverage without the mesh file's precision tolerance (a point must have sigma <= 0)");
  app.add_option("--sample-spacing", spacing, "Coverage sample spacing (m); default mesh box diagonal / 2000")
      ->check(fg::cli::positive(1e3));
  app.add_option("--volume-resolution", resolution, "Union volume: rays along the longest box side")->capture_default_str()
      ->check(fg::cli::in_range(1, 4096));
  app.add_option("--export-envelope", export_path, "Also write the envelope tessellated (STL, OBJ, PLY, glTF by extension)");
  app.add_option("--export-level", export_level, "Tessellation level for --export-envelope (20*4^L triangles each)")->capture_default_str()
      ->check(fg::cli::in_range(0, 8));
  fg::verify_tool::QueryFlags query;  // the `query` subcommand
  fg::verify_tool::add_query_flags(app, query);

  return fg::cli::run(app, argc, argv, [&] {
    const auto start = std::chrono::steady_clock::now();
    if (*query.command) fg::verify_tool::check_query_flags(query);
    const fg::verify_tool::Inputs in = fg::verify_tool::read_inputs(mesh_path, env_path, fg::cli::placement_of(place));
    if (!export_path.empty())
      fg::check_saved_triangles(in.envelope.size() * 20.0 * std::pow(4.0, export_level),
                                "--export-envelope (20 x 4^level per super-ellipsoid)");
    if (*query.command) {
      const nlohmann::json q = fg::verify_tool::run_query(in, query);
      fg::OutputSet outputs({mesh_path, env_path});
      outputs.add(report, [&](std::ostream& o) { o << q.dump(2) << "\n"; });
      return outputs.commit();
    }
    fg::VerifyOptions opt;
    opt.coverage.seed = common.seed;
    opt.coverage.sample_spacing = spacing;
    opt.coverage.tolerance = exact_input ? 0.0 : in.precision.bound;
    opt.volume.resolution = resolution;
    fg::VerifyResult res;
    try {
      res = fg::verify_envelope(in.mesh, in.envelope, opt);
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      throw fg::InputError((what.rfind("mesh", 0) == 0 ? mesh_path + ": " : in.env_name + ": ") + what);
    }
    if (require_clearance >= 0 && !res.free_space.has_clearance)
      throw fg::InputError("--require-clearance: " + mesh_path + " has " + std::to_string(res.free_space.blades) +
                           " blade(s) with super-ellipsoids on fewer than two: no clearance to check");

    nlohmann::json j = fg::verify_report_json(res);
    fg::verify_tool::add_inputs(j, in, common.seed);
    const auto& c = res.coverage;
    const bool coverage_ok = require_coverage < 0 || (require_coverage >= 1.0 ? c.complete : c.covered_fraction >= require_coverage);
    const bool clearance_ok = require_clearance < 0 || res.free_space.min_clearance >= require_clearance;
    if (require_coverage >= 0) j["checks"]["coverage"] = {{"required", require_coverage}, {"pass", coverage_ok}};
    if (require_clearance >= 0) j["checks"]["clearance"] = {{"required", require_clearance}, {"pass", clearance_ok}};
    fg::OutputSet outputs({mesh_path, env_path});
    const fg::TriangleMesh exported = export_path.empty() ? fg::TriangleMesh{} : fg::tessellate(in.envelope, export_level);
    if (!export_path.empty()) outputs.add(export_path, fg::mesh_writer(exported, export_path));
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (timing.empty()) j["timing"] = {{"seconds", seconds}};
    outputs.add(report, [&](std::ostream& o) { o << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n"; });
    if (!timing.empty())
      outputs.add(timing, [&](std::ostream& o) { o << nlohmann::json({{"seconds", seconds}}).dump(2) << "\n"; });
    outputs.commit();

    fg::cli::info(fg::verify_tool::summary_line(res));
    if (!coverage_ok)
      throw fg::CheckFailed("coverage " + fg::format_double(c.covered_fraction) + " below required " + fg::format_double(require_coverage) +
                            ": " + std::to_string(c.uncovered_triangles) + " triangles in " + std::to_string(c.region_count) +
                            " region(s), worst " + fg::format_double(c.worst_outside) + " m outside");
    if (!clearance_ok)
      throw fg::CheckFailed("clearance " + fg::format_double(res.free_space.min_clearance) + " m below required " +
                            fg::format_double(require_clearance) + " m");
  });
}

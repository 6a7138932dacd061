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

namespace {

struct VerifyFlags {
  std::string mesh_path, env_path, report = "-", timing, export_path;
  double require_coverage = -1.0, require_clearance = -1.0, spacing = 0.0;
  int export_level = 4, resolution = 256;
  bool exact_input = false;
  fg::cli::PlacementFlags place;  // --scale, --transform
};

void add_verify_flags(CLI::App& app, VerifyFlags& f) {
  app.add_option("--mesh", f.mesh_path, "Blade mesh (STL, OBJ, PLY, ...)")->required();
  app.add_option("--envelope", f.env_path, "Envelope JSON, or - for stdin")->required();
  app.add_option("-r,--report", f.report, "Report JSON (default stdout; also query's output)");
  fg::cli::add_placement_flags(app, f.place, "mesh");
  app.add_option("--timing", f.timing, "Write the run time here instead of into the report (report stays byte-identical)");
  app.add_option("--require-coverage", f.require_coverage, "Exit 1 if the covered area fraction is below this (1.0: nothing may be outside)")
      ->check(fg::cli::in_range(0, 1));
  app.add_option("--require-clearance", f.require_clearance, "Exit 1 if two blades' super-ellipsoids come closer than this (m)")
      ->check(fg::cli::in_range(0, 1e3));
  app.add_flag("--exact-input", f.exact_input, "Coverage without the mesh file's precision tolerance (a point must have sigma <= 0)");
  app.add_option("--sample-spacing", f.spacing, "Coverage sample spacing (m); default mesh box diagonal / 2000")
      ->check(fg::cli::positive(1e3));
  app.add_option("--volume-resolution", f.resolution, "Union volume: rays along the longest box side")->capture_default_str()
      ->check(fg::cli::in_range(1, 4096));
  app.add_option("--export-envelope", f.export_path, "Also write the envelope tessellated (STL, OBJ, PLY, glTF by extension)");
  app.add_option("--export-level", f.export_level, "Tessellation level for --export-envelope (20*4^L triangles each)")->capture_default_str()
      ->check(fg::cli::in_range(0, 8));
}

fg::VerifyResult verify(const VerifyFlags& f, const fg::verify_tool::Inputs& in, int seed) {
  fg::VerifyOptions opt;
  opt.coverage.seed = seed;
  opt.coverage.sample_spacing = f.spacing;
  opt.coverage.tolerance = f.exact_input ? 0.0 : in.precision.bound;
  opt.volume.resolution = f.resolution;
  fg::VerifyResult res;
  try {
    res = fg::verify_envelope(in.mesh, in.envelope, opt);
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    throw fg::InputError((what.rfind("mesh", 0) == 0 ? f.mesh_path + ": " : in.env_name + ": ") + what);
  }
  if (f.require_clearance >= 0 && !res.free_space.has_clearance)
    throw fg::InputError("--require-clearance: " + f.mesh_path + " has " + std::to_string(res.free_space.blades) +
                         " blade(s) with super-ellipsoids on fewer than two: no clearance to check");
  return res;
}

// The --require-* checks: into the report, and exit 1 (CheckFailed) after it is written.
struct Checks {
  bool coverage_ok = true, clearance_ok = true;
};

Checks add_checks(const VerifyFlags& f, const fg::VerifyResult& res, nlohmann::json& j) {
  const auto& c = res.coverage;
  Checks k;
  k.coverage_ok = f.require_coverage < 0 || (f.require_coverage >= 1.0 ? c.complete : c.covered_fraction >= f.require_coverage);
  k.clearance_ok = f.require_clearance < 0 || res.free_space.min_clearance >= f.require_clearance;
  if (f.require_coverage >= 0) j["checks"]["coverage"] = {{"required", f.require_coverage}, {"pass", k.coverage_ok}};
  if (f.require_clearance >= 0) j["checks"]["clearance"] = {{"required", f.require_clearance}, {"pass", k.clearance_ok}};
  return k;
}

void throw_failed(const VerifyFlags& f, const fg::VerifyResult& res, const Checks& k) {
  const auto& c = res.coverage;
  if (!k.coverage_ok)
    throw fg::CheckFailed("coverage " + fg::format_double(c.covered_fraction) + " below required " + fg::format_double(f.require_coverage) +
                          ": " + std::to_string(c.uncovered_triangles) + " triangles in " + std::to_string(c.region_count) +
                          " region(s), worst " + fg::format_double(c.worst_outside) + " m outside");
  if (!k.clearance_ok)
    throw fg::CheckFailed("clearance " + fg::format_double(res.free_space.min_clearance) + " m below required " +
                          fg::format_double(f.require_clearance) + " m");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fg-verify: check an envelope against the blade mesh: coverage (certified and sampled, to the mesh file's "
               "own precision), union volume, free gap per passage between neighbouring blades and clearance. JSON report "
               "on stdout (or -r FILE), one summary line on stderr. Exit 1 when a --require-* check fails. `fg-verify "
               "query ...`: distances from points and segments, and passage centrelines (JSON).", "fg-verify"};
  fg::cli::Common common;  // --seed, -q, -v, --progress, --version
  fg::cli::add_common(app, common);
  fg::cli::add_seed(app, common);
  VerifyFlags f;
  add_verify_flags(app, f);
  fg::verify_tool::QueryFlags query;  // the `query` subcommand
  fg::verify_tool::add_query_flags(app, query);

  return fg::cli::run(app, argc, argv, [&] {
    const auto start = std::chrono::steady_clock::now();
    if (*query.command) fg::verify_tool::check_query_flags(query);
    const fg::verify_tool::Inputs in = fg::verify_tool::read_inputs(f.mesh_path, f.env_path, fg::cli::placement_of(f.place));
    if (!f.export_path.empty())
      fg::check_saved_triangles(in.envelope.size() * 20.0 * std::pow(4.0, f.export_level),
                                "--export-envelope (20 x 4^level per super-ellipsoid)");
    fg::OutputSet outputs({f.mesh_path, f.env_path});
    if (*query.command) {
      const nlohmann::json q = fg::verify_tool::run_query(in, query);
      outputs.add(f.report, [&](std::ostream& o) { o << q.dump(2) << "\n"; });
      return outputs.commit();
    }
    const fg::VerifyResult res = verify(f, in, common.seed);
    nlohmann::json j = fg::verify_report_json(res);
    fg::verify_tool::add_inputs(j, in, common.seed);
    const Checks checks = add_checks(f, res, j);
    const fg::TriangleMesh exported = f.export_path.empty() ? fg::TriangleMesh{} : fg::tessellate(in.envelope, f.export_level);
    if (!f.export_path.empty()) outputs.add(f.export_path, fg::mesh_writer(exported, f.export_path));
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (f.timing.empty()) j["timing"] = {{"seconds", seconds}};
    outputs.add(f.report, [&](std::ostream& o) { o << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n"; });
    if (!f.timing.empty())
      outputs.add(f.timing, [&](std::ostream& o) { o << nlohmann::json({{"seconds", seconds}}).dump(2) << "\n"; });
    outputs.commit();
    fg::cli::info(fg::verify_tool::summary_line(res));
    throw_failed(f, res, checks);
  });
}

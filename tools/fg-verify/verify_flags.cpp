#include "verify_flags.hpp"

#include <stdexcept>

#include "common/cli.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"

namespace fg::verify_tool {


void add_verify_flags(CLI::App& app, VerifyFlags& f) {
  app.add_option("--mesh", f.mesh_path, "Blade mesh (STL, OBJ, PLY, ...)")->required();
  app.add_option("--envelope", f.env_path, "Envelope JSON, or - for stdin")->required();
  app.add_option("-r,--report", f.report, "Report JSON (default stdout; also query's output)");
  cli::add_placement_flags(app, f.place, "mesh");
  app.add_option("--timing", f.timing, "Write the run time here instead of into the report (report stays byte-identical)");
  app.add_option("--require-coverage", f.require_coverage, "Exit 1 if the covered area fraction is below this (1.0: nothing may be outside)")
      ->check(cli::in_range(0, 1));
  app.add_option("--require-clearance", f.require_clearance, "Exit 1 if two blades' super-ellipsoids come closer than this (m)")
      ->check(cli::in_range(0, 1e3));
  app.add_flag("--exact-input", f.exact_input, "Coverage without the mesh file's precision tolerance (a point must have sigma <= 0)");
  app.add_option("--sample-spacing", f.spacing, "Coverage sample spacing (m); default mesh box diagonal / 2000")
      ->check(cli::positive(1e3));
  app.add_option("--volume-resolution", f.resolution, "Union volume: rays along the longest box side")->capture_default_str()
      ->check(cli::in_range(1, 4096));
  app.add_option("--export-envelope", f.export_path, "Also write the envelope tessellated (STL, OBJ, PLY, glTF by extension)");
  app.add_option("--export-level", f.export_level, "Tessellation level for --export-envelope (20*4^L triangles each)")->capture_default_str()
      ->check(cli::in_range(0, 8));
}

VerifyResult verify(const VerifyFlags& f, const Inputs& in, int seed) {
  VerifyOptions opt;
  opt.coverage.seed = seed;
  opt.coverage.sample_spacing = f.spacing;
  opt.coverage.tolerance = f.exact_input ? 0.0 : in.precision.bound;
  opt.volume.resolution = f.resolution;
  VerifyResult res;
  try {
    res = verify_envelope(in.mesh, in.envelope, opt);
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    throw InputError((what.rfind("mesh", 0) == 0 ? f.mesh_path + ": " : in.env_name + ": ") + what);
  }
  if (f.require_clearance >= 0 && !res.free_space.has_clearance)
    throw InputError("--require-clearance: " + f.mesh_path + " has " + std::to_string(res.free_space.blades) +
                         " blade(s) with super-ellipsoids on fewer than two: no clearance to check");
  return res;
}


Checks add_checks(const VerifyFlags& f, const VerifyResult& res, nlohmann::json& j) {
  const auto& c = res.coverage;
  Checks k;
  k.coverage_ok = f.require_coverage < 0 || (f.require_coverage >= 1.0 ? c.complete : c.covered_fraction >= f.require_coverage);
  k.clearance_ok = f.require_clearance < 0 || res.free_space.min_clearance >= f.require_clearance;
  if (f.require_coverage >= 0) j["checks"]["coverage"] = {{"required", f.require_coverage}, {"pass", k.coverage_ok}};
  if (f.require_clearance >= 0) j["checks"]["clearance"] = {{"required", f.require_clearance}, {"pass", k.clearance_ok}};
  return k;
}

void throw_failed(const VerifyFlags& f, const VerifyResult& res, const Checks& k) {
  const auto& c = res.coverage;
  if (!k.coverage_ok)
    throw CheckFailed("coverage " + format_double(c.covered_fraction) + " below required " + format_double(f.require_coverage) +
                          ": " + std::to_string(c.uncovered_triangles) + " triangles in " + std::to_string(c.region_count) +
                          " region(s), worst " + format_double(c.worst_outside) + " m outside");
  if (!k.clearance_ok)
    throw CheckFailed("clearance " + format_double(res.free_space.min_clearance) + " m below required " +
                          format_double(f.require_clearance) + " m");
}

}  // namespace fg::verify_tool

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
#include "verify_flags.hpp"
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
  fg::verify_tool::VerifyFlags f;
  fg::verify_tool::add_verify_flags(app, f);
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
    const fg::VerifyResult res = fg::verify_tool::verify(f, in, common.seed);
    nlohmann::json j = fg::verify_report_json(res);
    fg::verify_tool::add_inputs(j, in, common.seed);
    const fg::verify_tool::Checks checks = fg::verify_tool::add_checks(f, res, j);
    const fg::TriangleMesh exported = f.export_path.empty() ? fg::TriangleMesh{} : fg::tessellate(in.envelope, f.export_level);
    if (!f.export_path.empty()) outputs.add(f.export_path, fg::mesh_writer(exported, f.export_path));
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (f.timing.empty()) j["timing"] = {{"seconds", seconds}};
    outputs.add(f.report, [&](std::ostream& o) { o << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n"; });
    if (!f.timing.empty())
      outputs.add(f.timing, [&](std::ostream& o) { o << nlohmann::json({{"seconds", seconds}}).dump(2) << "\n"; });
    outputs.commit();
    fg::cli::info(fg::verify_tool::summary_line(res));
    fg::verify_tool::throw_failed(f, res, checks);
  });
}

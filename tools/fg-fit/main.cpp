// fg-fit: one super-ellipsoid per cluster of a labelled PLY cloud (paper eqs. 7-14, our exact
// `optimal` mode, and the sphere / mvse baselines), written as envelope JSON (formats/README.md).
// A cloud with faces (fg-sample --mesh-vertices) is enclosed face by face: "enclosure": "faces".
// An unlabelled cloud is an error (exit 2): clustering is fg-cluster's job, and silently running
// a default clustering would hide which alpha/K produced the envelope.
#include <chrono>
#include <cmath>
#include <string>

#include "common/cli.hpp"
#include "common/fit_method.hpp"
#include "envelope_file.hpp"
#include "flags.hpp"
#include "transform.hpp"
#include "envelope/fit/fit_cache.hpp"
#include "envelope/fit/fit_envelope.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"
#include "formats/mesh_source.hpp"
#include "formats/ply.hpp"
#include "formats/ply_metadata.hpp"

int main(int argc, char** argv) {
  CLI::App app{"fg-fit: super-ellipsoid envelope of a labelled PLY cloud (eqs. 7-14)", "fg-fit"};
  fg::cli::Common common;
  fg::cli::add_common(app, common);
  std::string input = "-", output = "-", method_s = "optimal", timing, effort = "default";
  fg::FitEnvelopeOptions fo;
  bool no_cover = false;
  app.add_option("input", input, "Labelled PLY cloud (fg-cluster output), - for stdin");
  app.add_option("-o,--output", output, "Output envelope JSON (default stdout)");
  app.add_option("--method", method_s,
                 "optimal (never larger than paper, mvse or sphere) | paper (eqs. 9-14) | mvse (minimum-volume "
                 "super-ellipsoid) | sphere | mvee (minimum-volume ellipsoid, n = 1)")
      ->capture_default_str();
  app.add_option("--thickness", fo.fit.thickness, "Surface thickness t, m (0: measured from the cloud)")
      ->check(fg::cli::in_range(0, 1e3));
  app.add_option("--c-scale", fo.fit.c_scale, "paper: the third semi-axis c = t x this")->capture_default_str()
      ->check(fg::cli::positive(1e6));
  app.add_option("--rho", fo.fit.rho, "paper: growth gain of eq. 14")->capture_default_str()
      ->check(fg::cli::positive(1e3));
  app.add_option("--exponent", fo.fit.paper_exponent, "paper, mvse: the exponent n (optimal: the starting n)")->capture_default_str()
      ->check(fg::cli::in_range(1, 1e3));
  app.add_option("--max-exponent", fo.fit.max_exponent, "optimal: n searched in [1, this]")->capture_default_str()
      ->check(fg::cli::in_range(1, 1e3));
  app.add_option("--evaluations", fo.fit.evaluations, "optimal, mvse: optimiser evaluations per step")->capture_default_str()
      ->check(fg::cli::in_range(1, 1e7));
  fg::fit_tool::add_refine_options(app, fo);
  fg::fit_tool::add_effort_option(app, effort);
  app.add_flag("--no-cover", no_cover, "Ignore the cloud's cover_radius (enclose the points only)");
  app.add_option("--timing", timing, "Also write the fit's wall-clock time as JSON, s (kept out of the envelope)");
  std::string place_path;
  fg::cli::PlacementFlags place;
  fg::fit_tool::add_place_flags(app, place_path, place);

  return fg::cli::run(app, argc, argv, [&] {
    if (!place_path.empty()) return fg::fit_tool::place_envelope_file(place_path, place, output);
    fg::fit_tool::check_no_placement(place);
    const std::string name = fg::display_name(input);
    const fg::PointCloud cloud = fg::read_ply(input);
    if (!cloud.has_labels())
      throw fg::InputError(name + ": element vertex: property label missing (an unclustered cloud: run fg-cluster "
                                  "first, e.g. fg-cluster -k 6 cloud.ply | fg-fit)");
    if (cloud.size() == 0) throw fg::InputError(name + ": element vertex: the cloud is empty");
    fo.fit.method = fg::cli::parse_fit_method(method_s);
    fg::fit_tool::apply_effort(app, effort, fo);
    const fg::CloudMetadata meta = fg::read_metadata(cloud.comments, name);
    const std::optional<fg::MeshSource> source = fg::read_source_comment(cloud.comments, name);  // fg-sample's
    // the points-only warning is said only when the run succeeds, so that a failure stays one line
    const bool warn_points_only = fg::fit_tool::choose_enclosure(cloud, meta, no_cover, name, fo);
    const std::vector<fg::KnownFit> known = fg::read_known_fits(cloud.comments);  // fg-cluster's (fit_cache.hpp)
    fo.known = &known;
    const auto t0 = std::chrono::steady_clock::now();
    fg::FitEnvelopeResult r;
    try {
      r = fg::fit_envelope(cloud.points, cloud.normals, cloud.labels, fo);
    } catch (const std::invalid_argument& e) {
      throw fg::InputError(name + ": " + e.what());
    }
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (r.status != fg::FitEnvelopeResult::Status::ok) throw fg::CheckFailed(name + ": " + r.message);
    if (r.reused > 0) fg::cli::debug(name + ": " + std::to_string(r.reused) + " clusters as fitted by fg-cluster's search");

    fg::EnvelopeFile env = fg::fit_tool::envelope_file(r, fo, meta, cloud, method_s);
    if (source) env.extra["source"] = fg::source_json(*source);
    fg::OutputSet outputs({input});
    outputs.add(output, [&](std::ostream& o) { fg::write_envelope(o, env); });
    if (!timing.empty())
      outputs.add(timing, [&](std::ostream& o) { o << "{\"solve_time_s\": " << fg::format_double(secs) << "}\n"; });
    outputs.commit();
    if (warn_points_only)
      fg::cli::warn("cloud has no cover_radius: the envelope encloses the points, not necessarily the mesh");
    fg::fit_tool::report(r, fo, cloud, name, method_s);
  });
}

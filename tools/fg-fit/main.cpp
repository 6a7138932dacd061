// fg-fit: one super-ellipsoid per cluster of a labelled PLY cloud (paper eqs. 7-14, our exact
// `optimal` mode, and the sphere / mvse baselines), written as envelope JSON (CONTRACT.md).
// A cloud with faces (fg-sample --mesh-vertices) is enclosed face by face: "enclosure": "faces".
// An unlabelled cloud is an error (exit 2): clustering is fg-cluster's job, and silently running
// a default clustering would hide which alpha/K produced the envelope.
#include <chrono>
#include <cmath>
#include <string>

#include "common/cli.hpp"
#include "envelope/fit/fit_envelope.hpp"
#include "formats/envelope_json.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"
#include "formats/ply.hpp"
#include "formats/ply_metadata.hpp"

int main(int argc, char** argv) {
  CLI::App app{"fg-fit: super-ellipsoid envelope of a labelled PLY cloud (eqs. 7-14)", "fg-fit"};
  fg::cli::Common common;
  fg::cli::add_common(app, common);
  std::string input = "-", output = "-", method_s = "optimal", timing;
  fg::FitEnvelopeOptions fo;
  bool no_cover = false;
  app.add_option("input", input, "Labelled PLY cloud (fg-cluster output), - for stdin");
  app.add_option("-o,--output", output, "Output envelope JSON (default stdout)");
  app.add_option("--method", method_s, "paper | optimal | sphere | mvse | mvee (CGAL min ellipsoid, n = 1)")->capture_default_str();
  app.add_option("--thickness", fo.fit.thickness, "Surface thickness t (m); 0 = measured from the cloud")
      ->check(fg::cli::in_range(0, 1e3));
  app.add_option("--c-scale", fo.fit.c_scale, "paper: c = t x this")->capture_default_str()
      ->check(fg::cli::positive(1e6));
  app.add_option("--rho", fo.fit.rho, "paper: growth gain of eq. 14")->capture_default_str()
      ->check(fg::cli::positive(1e3));
  app.add_option("--exponent", fo.fit.paper_exponent, "paper, mvse: n (optimal: starting n)")->capture_default_str()
      ->check(fg::cli::in_range(1, 1e3));
  app.add_option("--max-exponent", fo.fit.max_exponent, "optimal: n searched in [1, this]")->capture_default_str()
      ->check(fg::cli::in_range(1, 1e3));
  app.add_option("--evaluations", fo.fit.evaluations, "optimal/mvse: NLopt evaluations per step")->capture_default_str()
      ->check(fg::cli::in_range(1, 1e7));
  app.add_option("--refine", fo.refine,
                 "optimal: rounds of Lloyd on volume after the fit (each element moves to the super-ellipsoid "
                 "holding it deepest, changed clusters refitted; never larger), 0 = off")
      ->capture_default_str()
      ->check(fg::cli::in_range(0, 1e4));
  app.add_flag("--no-cover", no_cover, "Ignore the cloud's cover_radius (enclose the points only)");
  app.add_option("--timing", timing, "Write {\"solve_time_s\": ...} to this file (kept out of the envelope)");

  return fg::cli::run(app, argc, argv, [&] {
    const std::string name = fg::display_name(input);
    const fg::PointCloud cloud = fg::read_ply(input);
    if (!cloud.has_labels())
      throw fg::InputError(name + ": element vertex: property label missing (an unclustered cloud: run fg-cluster "
                                  "first, e.g. fg-cluster -k 6 cloud.ply | fg-fit)");
    if (cloud.size() == 0) throw fg::InputError(name + ": element vertex: the cloud is empty");
    if (method_s == "paper") fo.fit.method = fg::FitMethod::paper;
    else if (method_s == "optimal") fo.fit.method = fg::FitMethod::optimal;
    else if (method_s == "sphere") fo.fit.method = fg::FitMethod::sphere;
    else if (method_s == "mvse") fo.fit.method = fg::FitMethod::mvse;
    else if (method_s == "mvee") fo.fit.method = fg::FitMethod::mvee;
    else throw fg::InputError("--method: expected paper, optimal, sphere, mvse or mvee, got '" + method_s + "'");
    const fg::CloudMetadata meta = fg::read_metadata(cloud.comments, name);
    bool warn_points_only = false;  // said only when the run succeeds, so that a failure stays one line
    if (cloud.has_faces()) {  // mesh cloud: every triangle enclosed exactly by its owner cluster
      if (meta.cover_radius)
        throw fg::InputError(name + ": the cloud has faces and a cover_radius comment: expected one of them");
      fo.faces = &cloud.faces;
    } else if (!no_cover && meta.cover_radius) {
      fo.cover_radius = *meta.cover_radius;
    } else if (!no_cover) {
      warn_points_only = true;
    }
    for (std::size_t i = 0; i < cloud.size(); ++i)
      if (cloud.labels[i] < 0)
        throw fg::InputError(name + ": vertex " + std::to_string(i) + ": label -1 (unassigned): every point must be in a cluster");
    const auto t0 = std::chrono::steady_clock::now();
    fg::FitEnvelopeResult r;
    try {
      r = fg::fit_envelope(cloud.points, cloud.normals, cloud.labels, fo);
    } catch (const std::invalid_argument& e) {
      throw fg::InputError(name + ": " + e.what());
    }
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (r.status != fg::FitEnvelopeResult::Status::ok) throw fg::CheckFailed(name + ": " + r.message);

    fg::EnvelopeFile env;
    env.method = method_s;
    env.has_alpha = meta.cluster && meta.cluster->alpha;
    if (env.has_alpha) env.alpha = *meta.cluster->alpha;
    for (std::size_t k = 0; k < r.superellipsoids.size(); ++k) {
      fg::EnvelopeRecord rec = fg::to_record(r.superellipsoids[k], r.points[k]);
      rec.extra["label"] = r.labels[k];
      if (fo.faces) rec.extra["faces"] = r.faces[k];
      env.superellipsoids.push_back(rec);
      env.total_volume += rec.volume;
    }
    env.extra["k"] = static_cast<long>(r.superellipsoids.size());
    if (meta.cluster && !meta.cluster->normals.empty()) env.extra["normals"] = meta.cluster->normals;
    if (meta.cluster && !meta.cluster->part_alphas.empty())  // fg-cluster --parts
      env.extra["part_alphas"] = meta.cluster->part_alphas;
    env.extra["thickness"] = r.thickness;
    env.extra["thickness_source"] = r.thickness_measured ? "measured" : (fo.fit.thickness > 0 ? "flag" : "fallback");
    env.extra["cover_radius"] = fo.cover_radius;
    if (fo.refine > 0 && fo.fit.method == fg::FitMethod::optimal) {
      env.extra["refine_rounds"] = static_cast<long>(r.refine_rounds);
      env.extra["refine_moves"] = r.refine_moves;
      env.extra["unrefined_volume"] = r.unrefined_volume;
    }
    env.extra["enclosure"] = fo.faces ? "faces" : fo.cover_radius > 0 ? "cover" : "points";
    if (fo.faces) env.extra["faces"] = static_cast<long>(cloud.faces.size());
    fg::OutputSet outputs({input});
    outputs.add(output, [&](std::ostream& o) { fg::write_envelope(o, env); });
    if (!timing.empty())
      outputs.add(timing, [&](std::ostream& o) { o << "{\"solve_time_s\": " << fg::format_double(secs) << "}\n"; });
    outputs.commit();
    if (warn_points_only)
      fg::cli::warn("cloud has no cover_radius: the envelope encloses the points, not necessarily the mesh");
    fg::cli::info(name + ": " + method_s + ", " + std::to_string(r.superellipsoids.size()) +
                  " super-ellipsoids, total volume " + fg::format_double(r.total_volume) + " m^3, t " +
                  fg::format_double(r.thickness) + " m, " +
                  (fo.faces ? "every one of " + std::to_string(cloud.faces.size()) + " faces enclosed"
                            : "cover radius " + fg::format_double(fo.cover_radius) + " m"));
    if (fo.fit.method == fg::FitMethod::optimal)
      fg::cli::debug("volume after each step: paper pose " + fg::format_double(r.stages.paper_pose) +
                     ", about normal " + fg::format_double(r.stages.about_normal) + ", full rotation " +
                     fg::format_double(r.stages.full_rotation) + ", centre " + fg::format_double(r.stages.centre) +
                     ", exponent " + fg::format_double(r.stages.exponent) +
                     ", best baseline " + fg::format_double(r.stages.best_baseline) + ", kept " + fg::format_double(r.stages.kept));
  });
}

#include "envelope_file.hpp"

#include "cli.hpp"
#include "formats/io.hpp"

namespace fg::fit_tool {

EnvelopeFile envelope_file(const FitEnvelopeResult& r, const FitEnvelopeOptions& fo, const CloudMetadata& meta,
                           const PointCloud& cloud, const std::string& method_s) {
  EnvelopeFile env;
  env.method = method_s;
  env.has_alpha = meta.cluster && meta.cluster->alpha;
  if (env.has_alpha) env.alpha = *meta.cluster->alpha;
  for (std::size_t k = 0; k < r.superellipsoids.size(); ++k) {
    EnvelopeRecord rec = to_record(r.superellipsoids[k], r.points[k]);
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
  if (fo.refine > 0 && fo.fit.method == FitMethod::optimal) {
    env.extra["refine_rounds"] = static_cast<long>(r.refine_rounds);
    env.extra["refine_moves"] = r.refine_moves;
    if (fo.merge_split > 0) env.extra["merge_splits"] = r.merge_splits;
    if (fo.shift > 0) env.extra["shifts"] = r.shifts;
    env.extra["unrefined_volume"] = r.unrefined_volume;
  }
  env.extra["enclosure"] = fo.faces ? "faces" : fo.cover_radius > 0 ? "cover" : "points";
  if (fo.faces) env.extra["faces"] = static_cast<long>(cloud.faces.size());
  return env;
}

void report(const FitEnvelopeResult& r, const FitEnvelopeOptions& fo, const PointCloud& cloud,
            const std::string& name, const std::string& method_s) {
  cli::info(name + ": " + method_s + ", " + std::to_string(r.superellipsoids.size()) +
                " super-ellipsoids, total volume " + cli::qty(r.total_volume, "m^3") + ", t " +
                cli::qty(r.thickness, "m") + ", " +
                (fo.faces ? "every one of " + std::to_string(cloud.faces.size()) + " faces enclosed"
                          : "cover radius " + cli::qty(fo.cover_radius, "m")));
  if (fo.fit.method != FitMethod::optimal) return;
  if (fo.refine > 0)
    cli::debug("refinement: " + cli::qty(r.unrefined_volume, "m^3") + " before it, " +
               std::to_string(r.refine_rounds) + " Lloyd rounds, " + std::to_string(r.shifts) + " shifts; " +
               std::to_string(r.shift_screens) + " shift candidates screened, " +
               std::to_string(r.shift_screens_reused) + " not screened again");
  // Clusters taken from fg-cluster's fits (fit_cache.hpp) went through no stage here.
  const std::size_t fitted_here = r.superellipsoids.size() - static_cast<std::size_t>(r.reused);
  if (fitted_here == 0) {
    cli::debug("volume after each step: none measured (every cluster as fitted by fg-cluster's search)");
    return;
  }
  cli::debug("volume after each step" +
             (r.reused > 0 ? " (the " + std::to_string(fitted_here) + " clusters fitted here)" : std::string()) +
             " (m^3): paper pose " + cli::num(r.stages.paper_pose) + ", about normal " +
             cli::num(r.stages.about_normal) + ", full rotation " + cli::num(r.stages.full_rotation) +
             ", centre " + cli::num(r.stages.centre) + ", exponent " + cli::num(r.stages.exponent) +
             ", best baseline " + cli::num(r.stages.best_baseline) + ", kept " + cli::num(r.stages.kept));
}

}  // namespace fg::fit_tool

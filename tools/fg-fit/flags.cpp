#include "flags.hpp"

#include "cli.hpp"
#include "formats/error.hpp"

namespace fg::fit_tool {

void add_refine_options(CLI::App& app, FitEnvelopeOptions& fo) {
  fo.refine = 10;
  fo.shift = 3;  // up to 3 boundary shifts (the neighbour grows), each followed by rounds again
  app.add_option("--refine", fo.refine,
                 "optimal: rounds of Lloyd on volume after the fit (each element moves to the super-ellipsoid "
                 "holding it deepest, changed clusters refitted; never larger), 0 = off (the input labels' clusters)")
      ->capture_default_str()
      ->check(fg::cli::in_range(0, 1e4));
  // The moves after the rounds: a count each, taken only when the total volume falls.
  const auto moves = [&](const char* flag, int& count, const std::string& what) {
    app.add_option(flag, count,
                   "optimal, with --refine: at most this many " + what + " after the rounds (taken only when the "
                   "total volume falls), 0 = none")
        ->capture_default_str()
        ->check(fg::cli::in_range(0, 1e3));
  };
  moves("--shift", fo.shift, "boundary shifts (elements near a neighbour move to it, which grows)");
  moves("--merge-split", fo.merge_split, "merge-split moves (split the largest cluster, merge the pair that gains most)");
}

void add_effort_option(CLI::App& app, std::string& effort) {
  app.add_option("--effort", effort,
                 "optimal: quick (3 Lloyd rounds, no shifts, 30 evaluations per step, steps stop below 1% gain, "
                 "exact active-set semi-axis solves) | "
                 "default (--refine 10 --shift 3, 60 evaluations, steps stop below 0.1%) | thorough (--refine 20 "
                 "--shift 6, every search step to convergence, moves down to 0.01%); --refine, --shift and "
                 "--evaluations given explicitly win (docs/envelope.md: volume against time)")
      ->capture_default_str();
}

void apply_effort(const CLI::App& app, const std::string& effort, FitEnvelopeOptions& fo) {
  struct Level {
    const char* name;
    int refine, shift, evaluations;
    double step_tolerance, min_gain;
    bool exact_axes;
  };
  static constexpr Level kLevels[] = {{"quick", 3, 0, 30, 1e-2, 1e-2, true},
                                      {"default", 10, 3, 60, 1e-3, 1e-3, false},
                                      {"thorough", 20, 6, 60, 1e-9, 1e-4, false}};
  for (const Level& l : kLevels) {
    if (effort != l.name) continue;
    if (fo.fit.method != FitMethod::optimal) return;  // the baselines are defined without effort
    if (app.count("--refine") == 0) fo.refine = l.refine;
    if (app.count("--shift") == 0) fo.shift = l.shift;
    if (app.count("--evaluations") == 0) fo.fit.evaluations = l.evaluations;
    fo.fit.step_tolerance = l.step_tolerance;
    fo.refine_min_gain = l.min_gain;
    fo.fit.exact_axes = l.exact_axes;
    return;
  }
  throw InputError("--effort: expected quick, default or thorough, got '" + effort + "'");
}

bool choose_enclosure(const PointCloud& cloud, const CloudMetadata& meta, bool no_cover, const std::string& name,
                      FitEnvelopeOptions& fo) {
  bool warn_points_only = false;
  if (cloud.has_faces()) {  // mesh cloud: every triangle enclosed exactly by its owner cluster
    if (meta.cover_radius)
      throw InputError(name + ": the cloud has faces and a cover_radius comment: expected one of them");
    fo.faces = &cloud.faces;
  } else if (!no_cover && meta.cover_radius) {
    fo.cover_radius = *meta.cover_radius;
  } else if (!no_cover) {
    warn_points_only = true;
  }
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (cloud.labels[i] < 0)
      throw InputError(name + ": vertex " + std::to_string(i) + ": label -1 (unassigned): every point must be in a cluster");
  return warn_points_only;
}

}  // namespace fg::fit_tool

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

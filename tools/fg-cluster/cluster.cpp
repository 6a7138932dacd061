#include "cluster.hpp"

#include <cmath>
#include <memory>
#include <optional>
#include <set>

#include "choice.hpp"
#include "envelope/fit/cluster_components.hpp"
#include "cli.hpp"
#include "fit_method.hpp"
#include "formats/envelope_json.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"
#include "formats/ply_metadata.hpp"

namespace fg::cluster_tool {

void add_flags(CLI::App& app, Flags& f) {
  app.add_option("input", f.input, "PLY cloud with normals, - for stdin");
  app.add_option("-o,--output", f.output, "Output PLY (default stdout)");
  app.add_option("-k", f.so.kmeans.k, "Number of clusters K")->capture_default_str()
      ->check(cli::in_range(1, static_cast<double>(kMaxSuperellipsoids)));
  app.add_option("--alpha", f.alpha_s, "Weight of the normal term in [0, 1], or 'search'")->capture_default_str();
  app.add_option("--normals", f.normals_s, "oriented (eq. 5 as written) | unoriented (|n . n_bar|)")
      ->capture_default_str();
  app.add_option("--search", f.search_s, "Alpha search: brent (a grid, then Brent's method) | ga (genetic algorithm, Remark 1)")
      ->capture_default_str();
  app.add_option("--evaluations", f.so.evaluations, "brent: alphas evaluated")->capture_default_str()
      ->check(cli::in_range(1, 10000));
  app.add_option("--population", f.so.population, "ga: population")->capture_default_str()
      ->check(cli::in_range(2, 10000));
  app.add_option("--generations", f.so.generations, "ga: generations")->capture_default_str()
      ->check(cli::in_range(1, 10000));
  app.add_option("--max-iterations", f.so.kmeans.max_iterations, "k-means: at most this many iterations")->capture_default_str()
      ->check(cli::in_range(1, 1e6));
  app.add_option("--tolerance", f.so.kmeans.tolerance, "k-means: stop when no centre moves more than this, m")->capture_default_str()
      ->check(cli::in_range(0, 1e3));
  app.add_option("--method", f.method_s, "Search objective: the fg-fit method (paper | optimal | sphere | mvse | mvee)")
      ->capture_default_str();
  app.add_option("--thickness", f.so.fit.fit.thickness, "Search objective: surface thickness t, m (0: measured from the cloud)")
      ->check(cli::in_range(0, 1e3));
  app.add_option("--max-exponent", f.so.fit.fit.max_exponent,
                 "Search objective, optimal: n searched in [1, this] (give fg-fit the same --max-exponent: it then "
                 "takes the search's fit of the winning clusters instead of fitting them again)")
      ->capture_default_str()
      ->check(cli::in_range(1, 1e3));
  app.add_option("--rerank", f.so.rerank,
                 "Objective fast: the R alphas of smallest proxy volume, and alpha 0, refitted with the full fit; the "
                 "smallest full volume wins (0 = off)")
      ->capture_default_str();
  app.add_option("--restarts", f.so.restarts,
                 "With --rerank: alpha 0 also from this many further k-means seeds (seed+1, ...), refitted in full "
                 "beside the re-ranked alphas; the smallest full volume wins (0 = the given seed only)")
      ->capture_default_str()
      ->check(cli::in_range(0, 100));
  app.add_option("--restarts-at", f.restarts_at_s,
                 "With --restarts: zero-and-best (alpha 0 and the alpha of smallest proxy volume at the further "
                 "seeds, so that the fitted volume chooses among the seeds at the searched alpha too; "
                 "docs/envelope.md) | zero (alpha 0 only)")
      ->capture_default_str();
  app.add_option("--objective", f.objective_s,
                 "Search objective for --method optimal: fast (a quick stand-in of the fit) | full (fg-fit's fit)")
      ->capture_default_str();
  app.add_option("--parts", f.parts_s,
                 "auto: a mesh cloud of several separate parts (a sector) is clustered part by part, K split "
                 "by vertex count, so no cluster spans two blades | whole: one k-means over everything")
      ->capture_default_str();
  app.add_flag("--k-per-part", f.k_per_part,
               "-k counts clusters per separate part (blade) of a mesh cloud: K x parts in total (with --parts auto)");
  app.add_option("--weights", f.weights_s,
                 "none: every point weighs 1 (eq. 5-6) | area: a mesh cloud's vertices weigh their share of "
                 "the surface area in k-means (needs faces)")
      ->capture_default_str();
  app.add_flag("--ascii", f.ascii, "Write ASCII PLY");

}

namespace {

double fixed_alpha(const std::string& s) {
  const std::optional<double> a = parse_double(s);
  if (!a || !(*a >= 0.0 && *a <= 1.0))
    throw InputError("--alpha: must be a number in [0, 1] or 'search', got '" + s + "'");
  return *a;
}

// The library's status in words, naming the flags it came from (`k`: the K asked for).
void check(const ClusterCloudResult& c, int k, std::size_t n, const std::string& name) {
  using S = ClusterCloudResult::Status;
  const std::string ks = std::to_string(k), parts = std::to_string(c.parts);
  switch (c.status) {
    case S::ok: return;
    case S::k_out_of_range:
      throw InputError(name + ": -k: K = " + ks + " must be in [1, " + std::to_string(n) + "] (number of points)");
    case S::faces_and_cover_radius:
      throw InputError(name + ": the cloud has faces and a cover_radius comment: expected one of them");
    case S::k_per_part_points:
      throw InputError(name + ": -k: " + ks + " per part x " + parts + " parts exceeds the number of points");
    case S::k_per_part_limit:
      throw InputError(name + ": -k: " + ks + " per part x " + parts + " parts is more than the " +
                       std::to_string(kMaxSuperellipsoids) + " super-ellipsoids an envelope may hold");
    case S::k_below_parts:
      throw InputError(name + ": -k: K = " + std::to_string(c.k) + " is smaller than the " + parts +
                       " separate parts of the mesh (--parts whole to ignore them)");
    case S::no_feasible_alpha:
      throw InputError(name + (c.failed_part >= 0 ? ": part " + std::to_string(c.failed_part) : std::string()) +
                       ": no alpha in [0, 1] gives clusters that can be fitted (K too large?)");
  }
}

// -k K (a total) split over several parts: a loud warning when the parts got different counts
// (some blades then have fewer super-ellipsoids than others; -k N --k-per-part gives each N).
void warn_uneven_parts(const ClusterCloudResult& c, const PointCloud& cloud, const ClusterCloudOptions& o,
                       const std::string& name) {
  if (c.parts <= 1 || o.k_per_part) return;
  int count = 0;
  const std::vector<int> part = mesh_components(cloud.size(), cloud.faces, &count);
  std::vector<std::set<int>> labels(static_cast<std::size_t>(count));
  for (std::size_t i = 0; i < part.size(); ++i) labels[static_cast<std::size_t>(part[i])].insert(c.km.labels[i]);
  std::size_t lo = SIZE_MAX, hi = 0;
  for (const auto& l : labels) lo = std::min(lo, l.size()), hi = std::max(hi, l.size());
  if (lo == hi) return;
  const int per = (c.k + c.parts - 1) / c.parts;
  cli::warn(name + ": -k " + std::to_string(c.k) + " is spread over " + std::to_string(c.parts) +
            " separate parts (blades) by vertex count: " + std::to_string(lo) + " to " + std::to_string(hi) +
            " super-ellipsoids per part; -k " + std::to_string(per) + " --k-per-part gives every part " +
            std::to_string(per) + " (" + std::to_string(per * c.parts) + " in all)");
}

}  // namespace

ClusterCloudOptions options(const PointCloud& cloud, const Flags& f, std::uint64_t seed, const std::string& name) {
  ClusterCloudOptions o;
  AlphaSearchOptions& so = o.search = f.so;
  so.kmeans.normals = cli::parse_choice<NormalMode>(
      "--normals", f.normals_s, {{"oriented", NormalMode::oriented}, {"unoriented", NormalMode::unoriented}});
  so.method = cli::parse_choice<AlphaSearchMethod>("--search", f.search_s,
                                                   {{"ga", AlphaSearchMethod::ga}, {"brent", AlphaSearchMethod::brent}});
  so.kmeans.seed = seed;
  so.seed = seed;
  if (so.rerank < 0) throw InputError("--rerank: expected an integer >= 0, got " + std::to_string(so.rerank));
  so.objective = cli::parse_choice<AlphaObjective>("--objective", f.objective_s,
                                                   {{"fast", AlphaObjective::fast}, {"full", AlphaObjective::full}});
  so.restart_best = cli::parse_choice<bool>("--restarts-at", f.restarts_at_s,
                                             {{"zero", false}, {"zero-and-best", true}});
  so.fit.fit.method = cli::parse_fit_method(f.method_s);
  so.fit.cover_radius = read_metadata(cloud.comments, name).cover_radius.value_or(0.0);
  o.split_parts = cli::parse_choice<bool>("--parts", f.parts_s, {{"auto", true}, {"whole", false}});
  o.k_per_part = f.k_per_part;
  o.area_weights = cli::parse_choice<bool>("--weights", f.weights_s, {{"none", false}, {"area", true}});
  if (o.area_weights && cloud.faces.empty())
    throw InputError(name + ": --weights area needs a mesh cloud (a PLY with faces, e.g. from fg-sample)");
  if (f.alpha_s != "search") o.alpha = fixed_alpha(f.alpha_s);
  return o;
}

ClusterCloudResult cluster(const PointCloud& cloud, ClusterCloudOptions o, const std::string& name) {
  std::unique_ptr<cli::Progress> bar;
  if (!o.alpha && cli::progress_enabled()) {
    bar = std::make_unique<cli::Progress>("alpha search", 1000);
    o.search.progress = bar->callback();
  }
  const ClusterCloudResult c = cluster_cloud(cloud.points, cloud.normals, cloud.faces, o);
  if (bar) bar->finish();
  check(c, o.search.kmeans.k, cloud.size(), name);
  warn_uneven_parts(c, cloud, o, name);
  for (const auto& [a, v] : c.history)  // -v: the search's path, in evaluation order
    cli::debug(name + ": alpha " + cli::num(a) + " objective volume " + cli::qty(v, "m^3"));
  for (std::size_t i = 0; i < c.reranked.size(); ++i)
    cli::debug(name + ": re-ranked alpha " + cli::num(c.reranked[i].first) +
               (i < c.reranked_seeds.size() ? " k-means seed " + std::to_string(c.reranked_seeds[i]) : std::string()) +
               " full volume " + cli::qty(c.reranked[i].second, "m^3"));
  return c;
}

}  // namespace fg::cluster_tool

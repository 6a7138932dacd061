#include "cluster.hpp"

#include <cmath>
#include <memory>
#include <optional>

#include "choice.hpp"
#include "cli.hpp"
#include "envelope/fit/cluster_components.hpp"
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
  app.add_option("--search", f.search_s, "Alpha search: brent (grid + Brent; measured better, alpha_search.hpp) | ga (genetic, Remark 1)")
      ->capture_default_str();
  app.add_option("--evaluations", f.so.evaluations, "brent: alphas evaluated")->capture_default_str()
      ->check(cli::in_range(1, 10000));
  app.add_option("--population", f.so.population, "ga: population")->capture_default_str()
      ->check(cli::in_range(2, 10000));
  app.add_option("--generations", f.so.generations, "ga: generations")->capture_default_str()
      ->check(cli::in_range(1, 10000));
  app.add_option("--max-iterations", f.so.kmeans.max_iterations, "k-means iteration cap")->capture_default_str()
      ->check(cli::in_range(1, 1e6));
  app.add_option("--tolerance", f.so.kmeans.tolerance, "k-means: centre movement (m) to stop")->capture_default_str()
      ->check(cli::in_range(0, 1e3));
  app.add_option("--method", f.method_s, "Search objective: the fg-fit method (paper|optimal|sphere|mvse|mvee)")
      ->capture_default_str();
  app.add_option("--thickness", f.so.fit.fit.thickness, "Search objective: surface thickness t (m), 0 = measured")
      ->check(cli::in_range(0, 1e3));
  app.add_option("--rerank", f.so.rerank,
                 "Objective fast: the R alphas of smallest proxy volume, and alpha 0, refitted with the full fit; the "
                 "smallest full volume wins (0 = off)")
      ->capture_default_str();
  app.add_option("--objective", f.objective_s,
                 "Search objective for --method optimal: fast (proxy fit, fit_proxy.hpp) | full (fg-fit's fit)")
      ->capture_default_str();
  app.add_option("--parts", f.parts_s,
                 "auto: a mesh cloud of several separate parts (a sector) is clustered part by part, K split "
                 "by vertex count, so no cluster spans two blades | whole: one k-means over everything")
      ->capture_default_str();
  app.add_flag("--k-per-part", f.k_per_part,
               "-k counts clusters per separate part (blade) of a mesh cloud: K x parts in total (with --parts auto)");
  app.add_flag("--ascii", f.ascii, "Write ASCII PLY");

}

namespace {

double fixed_alpha(const std::string& s) {
  const std::optional<double> a = parse_double(s);
  if (!a || !(*a >= 0.0 && *a <= 1.0))
    throw InputError("--alpha: must be a number in [0, 1] or 'search', got '" + s + "'");
  return *a;
}

// The flags that do not depend on the cloud's parts, checked in the order the tool always did.
void check_options(const PointCloud& cloud, Flags& f, std::uint64_t seed, const std::string& name) {
  AlphaSearchOptions& so = f.so;
  if (so.kmeans.k < 1 || static_cast<std::size_t>(so.kmeans.k) > cloud.size())
    throw InputError(name + ": -k: K = " + std::to_string(so.kmeans.k) + " must be in [1, " +
                     std::to_string(cloud.size()) + "] (number of points)");
  so.kmeans.normals = cli::parse_choice<NormalMode>(
      "--normals", f.normals_s, {{"oriented", NormalMode::oriented}, {"unoriented", NormalMode::unoriented}});
  so.method = cli::parse_choice<AlphaSearchMethod>("--search", f.search_s,
                                                   {{"ga", AlphaSearchMethod::ga}, {"brent", AlphaSearchMethod::brent}});
  so.kmeans.seed = seed;
  so.seed = seed;
  if (so.rerank < 0) throw InputError("--rerank: expected an integer >= 0, got " + std::to_string(so.rerank));
  so.objective = cli::parse_choice<AlphaObjective>("--objective", f.objective_s,
                                                   {{"fast", AlphaObjective::fast}, {"full", AlphaObjective::full}});
  so.fit.fit.method = cli::parse_fit_method(f.method_s);
  so.fit.cover_radius = read_metadata(cloud.comments, name).cover_radius.value_or(0.0);
  if (cloud.has_faces()) {  // mesh cloud: the objective encloses every face (faces pass through)
    if (so.fit.cover_radius > 0.0)
      throw InputError(name + ": the cloud has faces and a cover_radius comment: expected one of them");
    so.fit.faces = &cloud.faces;
  }
}

// -k per part (--k-per-part): K x parts clusters in total.
void scale_k_per_part(const PointCloud& cloud, KMeansOptions& km, int parts, const std::string& name) {
  if (static_cast<std::size_t>(km.k) * parts > cloud.size())
    throw InputError(name + ": -k: " + std::to_string(km.k) + " per part x " + std::to_string(parts) +
                     " parts exceeds the number of points");
  km.k *= parts;
  if (static_cast<std::size_t>(km.k) > kMaxSuperellipsoids)
    throw InputError(name + ": -k: " + std::to_string(km.k / parts) + " per part x " + std::to_string(parts) +
                     " parts is more than the " + std::to_string(kMaxSuperellipsoids) +
                     " super-ellipsoids an envelope may hold");
}

void cluster_parts(const PointCloud& cloud, const Flags& f, const std::string& name, Clustering& c) {
  if (f.so.kmeans.k < c.parts)
    throw InputError(name + ": -k: K = " + std::to_string(f.so.kmeans.k) + " is smaller than the " +
                     std::to_string(c.parts) + " separate parts of the mesh (--parts whole to ignore them)");
  ComponentClusterOptions co;
  co.search = f.so;
  co.search_alpha = f.alpha_s == "search";
  if (!co.search_alpha) co.search.kmeans.alpha = c.alpha = fixed_alpha(f.alpha_s);
  const ComponentClusterResult r = cluster_components(cloud.points, cloud.normals, cloud.faces, co);
  if (r.status != ComponentClusterResult::Status::ok)
    throw InputError(name + ": part " + std::to_string(r.failed_part) +
                     ": no alpha in [0, 1] gives clusters that can be fitted (K too large?)");
  c.km.labels = r.labels, c.km.iterations = r.iterations;
  c.volume = r.volume, c.evaluations = r.evaluations, c.alpha = r.alphas[0];
  for (std::size_t i = 0; i < r.alphas.size(); ++i) {
    c.part_alphas += (i ? "," : "") + format_double(r.alphas[i]);
    if (r.alphas[i] != r.alphas[0]) c.alpha = std::nan("");
  }
}

void search(const PointCloud& cloud, Flags& f, const std::string& name, Clustering& c) {
  std::unique_ptr<cli::Progress> bar;
  if (cli::progress_enabled()) {
    bar = std::make_unique<cli::Progress>("alpha search", 1000);
    f.so.progress = bar->callback();
  }
  const AlphaSearchResult r = search_alpha(cloud.points, cloud.normals, f.so);
  if (bar) bar->finish();
  if (r.status != AlphaSearchResult::Status::ok)
    throw InputError(name + ": no alpha in [0, 1] gives clusters that can be fitted (K too large?)");
  for (const auto& [a, v] : r.history)  // -v: the search's path, in evaluation order
    cli::debug(name + ": alpha " + format_double(a) + " objective volume " + format_double(v) + " m^3");
  for (const auto& [a, v] : r.reranked)
    cli::debug(name + ": re-ranked alpha " + format_double(a) + " full volume " + format_double(v) + " m^3");
  c.alpha = r.alpha, c.volume = r.volume, c.evaluations = r.evaluations, c.km = r.clustering;
  if (r.volume_is_full) c.fitted = r.fit.fitted;
}

}  // namespace

Clustering cluster(const PointCloud& cloud, Flags& f, std::uint64_t seed, const std::string& name) {
  check_options(cloud, f, seed, name);
  enum class Parts { automatic, whole };
  const Parts parts_mode =
      cli::parse_choice<Parts>("--parts", f.parts_s, {{"auto", Parts::automatic}, {"whole", Parts::whole}});
  Clustering c;
  if (cloud.has_faces() && parts_mode == Parts::automatic) mesh_components(cloud.size(), cloud.faces, &c.parts);
  if (f.k_per_part && c.parts > 1) scale_k_per_part(cloud, f.so.kmeans, c.parts, name);
  if (c.parts > 1) {
    cluster_parts(cloud, f, name, c);
  } else if (f.alpha_s == "search") {
    search(cloud, f, name, c);
  } else {
    f.so.kmeans.alpha = c.alpha = fixed_alpha(f.alpha_s);
    c.km = normal_kmeans(cloud.points, cloud.normals, f.so.kmeans);
  }
  return c;
}

}  // namespace fg::cluster_tool

// fg-cluster: normal-weighted k-means (paper eqs. 5, 6) with the alpha search of Remark 1.
// Reads a PLY cloud with normals, writes it back with `int label`; every input comment is kept
// and `fghocbf cluster k K alpha A seed S normals M evaluations E volume V` is added. A face
// element (fg-sample --mesh-vertices) is written back unchanged; labels are on the vertices.
// A mesh cloud of several separate parts (a sector) is clustered part by part (--parts auto,
// cluster_components.hpp): the comment then reads `... parts P alphas a1,a2,...` and `alpha A`
// only when every part chose the same alpha. With --alpha search the comment ends
// `search S objective fast rerank R` (V is then the full fit's volume of the re-ranked winner),
// `objective fast` (--rerank 0: V is the proxy's) or `objective full`.
#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "common/cli.hpp"
#include "envelope/fit/alpha_search.hpp"
#include "envelope/fit/cluster_components.hpp"
#include "formats/envelope_json.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"
#include "formats/ply.hpp"
#include "formats/ply_metadata.hpp"

namespace {
double fixed_alpha(const std::string& s) {
  const std::optional<double> a = fg::parse_double(s);
  if (!a || !(*a >= 0.0 && *a <= 1.0))
    throw fg::InputError("--alpha: must be a number in [0, 1] or 'search', got '" + s + "'");
  return *a;
}
fg::FitMethod method_of(const std::string& m) {
  if (m == "paper") return fg::FitMethod::paper;
  if (m == "optimal") return fg::FitMethod::optimal;
  if (m == "sphere") return fg::FitMethod::sphere;
  if (m == "mvse") return fg::FitMethod::mvse;
  if (m == "mvee") return fg::FitMethod::mvee;
  throw fg::InputError("--method: expected paper, optimal, sphere, mvse or mvee, got '" + m + "'");
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fg-cluster: normal-weighted k-means of a PLY cloud (eqs. 5-6), alpha searched (Remark 1)",
               "fg-cluster"};
  fg::cli::Common common;
  fg::cli::add_common(app, common);
  std::string input = "-", output = "-", alpha_s = "search", normals_s = "oriented", search_s = "brent",
              method_s = "optimal";
  fg::AlphaSearchOptions so;
  bool ascii = false;
  app.add_option("input", input, "PLY cloud with normals, - for stdin");
  app.add_option("-o,--output", output, "Output PLY (default stdout)");
  app.add_option("-k", so.kmeans.k, "Number of clusters K")->capture_default_str()
      ->check(fg::cli::in_range(1, static_cast<double>(fg::kMaxSuperellipsoids)));
  app.add_option("--alpha", alpha_s, "Weight of the normal term in [0, 1], or 'search'")->capture_default_str();
  app.add_option("--normals", normals_s, "oriented (eq. 5 as written) | unoriented (|n . n_bar|)")
      ->capture_default_str();
  app.add_option("--search", search_s, "Alpha search: brent (grid + Brent; measured better, alpha_search.hpp) | ga (genetic, Remark 1)")
      ->capture_default_str();
  app.add_option("--evaluations", so.evaluations, "brent: alphas evaluated")->capture_default_str()
      ->check(fg::cli::in_range(1, 10000));
  app.add_option("--population", so.population, "ga: population")->capture_default_str()
      ->check(fg::cli::in_range(2, 10000));
  app.add_option("--generations", so.generations, "ga: generations")->capture_default_str()
      ->check(fg::cli::in_range(1, 10000));
  app.add_option("--max-iterations", so.kmeans.max_iterations, "k-means iteration cap")->capture_default_str()
      ->check(fg::cli::in_range(1, 1e6));
  app.add_option("--tolerance", so.kmeans.tolerance, "k-means: centre movement (m) to stop")->capture_default_str()
      ->check(fg::cli::in_range(0, 1e3));
  app.add_option("--method", method_s, "Search objective: the fg-fit method (paper|optimal|sphere|mvse|mvee)")
      ->capture_default_str();
  app.add_option("--thickness", so.fit.fit.thickness, "Search objective: surface thickness t (m), 0 = measured")
      ->check(fg::cli::in_range(0, 1e3));
  app.add_option("--rerank", so.rerank,
                 "Objective fast: the R alphas of smallest proxy volume, and alpha 0, refitted with the full fit; the "
                 "smallest full volume wins (0 = off)")
      ->capture_default_str();
  std::string objective_s = "fast";
  app.add_option("--objective", objective_s,
                 "Search objective for --method optimal: fast (proxy fit, fit_proxy.hpp) | full (fg-fit's fit)")
      ->capture_default_str();
  std::string parts_s = "auto";
  app.add_option("--parts", parts_s,
                 "auto: a mesh cloud of several separate parts (a sector) is clustered part by part, K split "
                 "by vertex count, so no cluster spans two blades | whole: one k-means over everything")
      ->capture_default_str();
  bool k_per_part = false;
  app.add_flag("--k-per-part", k_per_part,
               "-k counts clusters per separate part (blade) of a mesh cloud: K x parts in total (with --parts auto)");
  app.add_flag("--ascii", ascii, "Write ASCII PLY");

  return fg::cli::run(app, argc, argv, [&] {
    const std::string name = fg::display_name(input);
    fg::PointCloud cloud = fg::read_ply(input);
    if (cloud.size() == 0) throw fg::InputError(name + ": element vertex: the cloud is empty");
    if (so.kmeans.k < 1 || static_cast<std::size_t>(so.kmeans.k) > cloud.size())
      throw fg::InputError(name + ": -k: K = " + std::to_string(so.kmeans.k) + " must be in [1, " +
                           std::to_string(cloud.size()) + "] (number of points)");
    if (normals_s != "oriented" && normals_s != "unoriented")
      throw fg::InputError("--normals: expected oriented or unoriented, got '" + normals_s + "'");
    if (search_s != "ga" && search_s != "brent")
      throw fg::InputError("--search: expected ga or brent, got '" + search_s + "'");
    so.kmeans.normals = normals_s == "oriented" ? fg::NormalMode::oriented : fg::NormalMode::unoriented;
    so.kmeans.seed = common.seed;
    so.seed = common.seed;
    so.method = search_s == "ga" ? fg::AlphaSearchMethod::ga : fg::AlphaSearchMethod::brent;
    if (so.rerank < 0) throw fg::InputError("--rerank: expected an integer >= 0, got " + std::to_string(so.rerank));
    if (objective_s != "fast" && objective_s != "full")
      throw fg::InputError("--objective: expected fast or full, got '" + objective_s + "'");
    so.objective = objective_s == "fast" ? fg::AlphaObjective::fast : fg::AlphaObjective::full;
    so.fit.fit.method = method_of(method_s);
    so.fit.cover_radius = fg::read_metadata(cloud.comments, name).cover_radius.value_or(0.0);
    if (cloud.has_faces()) {  // mesh cloud: the objective encloses every face (faces pass through)
      if (so.fit.cover_radius > 0.0)
        throw fg::InputError(name + ": the cloud has faces and a cover_radius comment: expected one of them");
      so.fit.faces = &cloud.faces;
    }
    if (parts_s != "auto" && parts_s != "whole")
      throw fg::InputError("--parts: expected auto or whole, got '" + parts_s + "'");
    double alpha = 0.0, volume = 0.0;
    int evaluations = 0, parts = 1;
    if (cloud.has_faces() && parts_s == "auto") fg::mesh_components(cloud.size(), cloud.faces, &parts);
    if (k_per_part && parts > 1) {
      if (static_cast<std::size_t>(so.kmeans.k) * parts > cloud.size())
        throw fg::InputError(name + ": -k: " + std::to_string(so.kmeans.k) + " per part x " + std::to_string(parts) +
                             " parts exceeds the number of points");
      so.kmeans.k *= parts;
      if (static_cast<std::size_t>(so.kmeans.k) > fg::kMaxSuperellipsoids)
        throw fg::InputError(name + ": -k: " + std::to_string(so.kmeans.k / parts) + " per part x " +
                             std::to_string(parts) + " parts is more than the " +
                             std::to_string(fg::kMaxSuperellipsoids) + " super-ellipsoids an envelope may hold");
    }
    std::string part_alphas;  // "a1,a2,..." when parts > 1
    fg::KMeansResult km;
    if (parts > 1) {
      if (so.kmeans.k < parts)
        throw fg::InputError(name + ": -k: K = " + std::to_string(so.kmeans.k) + " is smaller than the " +
                             std::to_string(parts) + " separate parts of the mesh (--parts whole to ignore them)");
      fg::ComponentClusterOptions co;
      co.search = so;
      co.search_alpha = alpha_s == "search";
      if (!co.search_alpha) co.search.kmeans.alpha = alpha = fixed_alpha(alpha_s);
      const fg::ComponentClusterResult r = fg::cluster_components(cloud.points, cloud.normals, cloud.faces, co);
      if (r.status != fg::ComponentClusterResult::Status::ok)
        throw fg::InputError(name + ": part " + std::to_string(r.failed_part) +
                             ": no alpha in [0, 1] gives clusters that can be fitted (K too large?)");
      km.labels = r.labels, km.iterations = r.iterations;
      volume = r.volume, evaluations = r.evaluations, alpha = r.alphas[0];
      for (std::size_t c = 0; c < r.alphas.size(); ++c) {
        part_alphas += (c ? "," : "") + fg::format_double(r.alphas[c]);
        if (r.alphas[c] != r.alphas[0]) alpha = std::nan("");
      }
    } else if (alpha_s == "search") {
      std::unique_ptr<fg::cli::Progress> bar;
      if (fg::cli::progress_enabled()) {
        bar = std::make_unique<fg::cli::Progress>("alpha search", 1000);
        so.progress = bar->callback();
      }
      const fg::AlphaSearchResult r = fg::search_alpha(cloud.points, cloud.normals, so);
      if (bar) bar->finish();
      if (r.status != fg::AlphaSearchResult::Status::ok)
        throw fg::InputError(name + ": no alpha in [0, 1] gives clusters that can be fitted (K too large?)");
      for (const auto& [a, v] : r.history)  // -v: the search's path, in evaluation order
        fg::cli::debug(name + ": alpha " + fg::format_double(a) + " objective volume " + fg::format_double(v) + " m^3");
      for (const auto& [a, v] : r.reranked)
        fg::cli::debug(name + ": re-ranked alpha " + fg::format_double(a) + " full volume " + fg::format_double(v) + " m^3");
      alpha = r.alpha, volume = r.volume, evaluations = r.evaluations, km = r.clustering;
    } else {
      so.kmeans.alpha = alpha = fixed_alpha(alpha_s);
      km = fg::normal_kmeans(cloud.points, cloud.normals, so.kmeans);
    }
    cloud.labels = km.labels;
    // One alpha, or (parts searched separately, alphas differing) none and the list per part.
    const std::string alpha_txt = std::isnan(alpha) ? "" : " alpha " + fg::format_double(alpha);
    fg::ClusterMetadata meta{.k = so.kmeans.k, .seed = common.seed, .normals = normals_s};
    if (!std::isnan(alpha)) meta.alpha = alpha;
    if (parts > 1) meta.parts = parts, meta.part_alphas = part_alphas;
    if (alpha_s == "search") {
      const bool fast = so.objective == fg::AlphaObjective::fast && so.fit.fit.method == fg::FitMethod::optimal;
      meta.search = fg::ClusterMetadata::Search{.evaluations = evaluations, .volume = volume, .method = search_s,
                                                .objective = fast ? "fast" : "full"};
      if (fast && so.rerank > 0) meta.search->rerank = so.rerank;
    }
    fg::append_metadata(cloud.comments, {.cluster = meta});
    fg::cli::info(name + ": K " + std::to_string(so.kmeans.k) +
                  (parts > 1 ? " over " + std::to_string(parts) + " parts, alphas " + part_alphas : "," + alpha_txt) +
                  (alpha_s == "search" ? ", total volume " + fg::format_double(volume) + " m^3 after " +
                                             std::to_string(evaluations) + " evaluations"
                                       : "") +
                  ", " + std::to_string(km.iterations) + " k-means iterations");
    fg::PlyWriteOptions w;
    if (ascii) w.encoding = fg::PlyEncoding::ascii;
    fg::write_ply(output, cloud, w, {input});
  });
}

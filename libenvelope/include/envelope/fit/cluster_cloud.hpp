// One clustering of a cloud, as fg-cluster runs it: the checks of K against the cloud, then
// normal-weighted k-means at a fixed alpha (eqs. 5-6), the alpha search of Remark 1
// (alpha_search.hpp), or either of them part by part on a mesh cloud of several separate parts
// (cluster_components.hpp). Statuses instead of messages: the tool that called it words them
// (the library names no flag). Deterministic for the same inputs and options.
#pragma once
#include <Eigen/Core>
#include <array>
#include <optional>
#include <utility>
#include <vector>

#include "envelope/fit/alpha_search.hpp"
#include "envelope/fit/fit_cache.hpp"
#include "envelope/fit/kmeans.hpp"

namespace fg {

struct ClusterCloudOptions {
  // kmeans.k: clusters in total, or per part (k_per_part); kmeans.seed, normals, iteration cap;
  // the search's method, budget and objective; fit.fit (method, thickness) and fit.cover_radius
  // (the cloud's cover radius, 0 = none). fit.faces is set here from `faces`.
  AlphaSearchOptions search;
  std::optional<double> alpha;  // a fixed alpha in [0, 1]; empty = searched (Remark 1)
  bool split_parts = true;      // a mesh cloud of several separate parts: cluster part by part
  bool k_per_part = false;      // search.kmeans.k counts clusters per separate part
  // A mesh cloud's k-means weighs each vertex by its share of the area (mesh_vertex_areas; part
  // by part with split_parts). Ignored without faces; sets search.kmeans.weights.
  bool area_weights = false;
};

struct ClusterCloudResult {
  enum class Status {
    ok,
    k_out_of_range,          // K < 1 or K > number of points
    faces_and_cover_radius,  // a mesh cloud (faces) that also carries a cover radius
    k_per_part_points,       // K per part x parts > number of points
    k_per_part_limit,        // K per part x parts > kMaxSuperellipsoids
    k_below_parts,           // K smaller than the number of separate parts
    no_feasible_alpha,       // no alpha in [0, 1] gives clusters that can be fitted
  };
  Status status = Status::ok;
  int k = 0;                        // clusters in total (K x parts with k_per_part)
  int parts = 1;                    // separate parts clustered one by one (split_parts)
  int failed_part = -1;             // no_feasible_alpha on a part (parts > 1), else -1
  KMeansResult km;                  // labels (one per point, 0..k-1) and iterations
  double alpha = 0.0;               // the alpha used; NaN when the parts chose different ones
  std::vector<double> part_alphas;  // the alpha of every part (parts > 1)
  double volume = 0.0;              // searched: objective volume at the chosen alpha(s), m^3
  int evaluations = 0;              // searched: distinct alphas evaluated (summed over parts)
  std::vector<KnownFit> fitted;     // the search's full fit of these clusters, or empty (on a
                                    // sector: every part's, its re-ranking at the whole cloud's t)
  std::vector<std::pair<double, double>> history;   // searched, one part: (alpha, objective volume)
  std::vector<std::pair<double, double>> reranked;  // searched, one part: (alpha, full volume)
  std::vector<std::uint64_t> reranked_seeds;        // and the k-means seed of each
};

// points, normals: N x 3 (metres, unit normals); faces: triangles over them, or empty (a plain
// cloud). The options are copied (opt.search.fit.faces is pointed at `faces`). Throws
// std::invalid_argument as normal_kmeans / search_alpha do for malformed arrays.
ClusterCloudResult cluster_cloud(const std::vector<Eigen::Vector3d>& points,
                                 const std::vector<Eigen::Vector3d>& normals,
                                 const std::vector<std::array<int, 3>>& faces, const ClusterCloudOptions& opt);

}  // namespace fg

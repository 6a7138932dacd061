#include "envelope/fit/cluster_cloud.hpp"

#include <cmath>
#include <stdexcept>

#include "envelope/fit/cluster_components.hpp"
#include "fit_common.hpp"
#include "formats/envelope_json.hpp"

namespace fg {
namespace {

using Status = ClusterCloudResult::Status;

void by_parts(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
              const std::vector<std::array<int, 3>>& faces, const ClusterCloudOptions& opt, ClusterCloudResult& c) {
  if (c.k < c.parts) {
    c.status = Status::k_below_parts;
    return;
  }
  ComponentClusterOptions co;
  co.search = opt.search;
  co.search.kmeans.k = c.k;
  co.search_alpha = !opt.alpha;
  // The re-ranking's full fits at the whole cloud's thickness, by fg-fit's rule (fit_envelope):
  // they are then fits of the clusters fg-fit fits, and are handed down (fit_cache.hpp).
  if (co.search_alpha && !(co.search.fit.fit.thickness > 0.0)) {
    bool measured = false;
    try {
      co.search.rerank_thickness = detail::resolve_thickness(points, normals, co.search.fit.fit, measured);
    } catch (const std::invalid_argument&) {  // paper mode on a cloud without opposite faces:
    }                                          // each part's own rule (and its error)
  }
  co.area_weights = opt.area_weights;
  if (opt.alpha) co.search.kmeans.alpha = *opt.alpha;
  const ComponentClusterResult r = cluster_components(points, normals, faces, co);
  if (r.status != ComponentClusterResult::Status::ok) {
    c.status = Status::no_feasible_alpha, c.failed_part = r.failed_part;
    return;
  }
  c.km.labels = r.labels, c.km.iterations = r.iterations;
  c.volume = r.volume, c.evaluations = r.evaluations, c.alpha = r.alphas[0], c.part_alphas = r.alphas;
  c.fitted = r.fitted;
  for (const double a : r.alphas)
    if (a != r.alphas[0]) c.alpha = std::nan("");
}

void searched(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
              AlphaSearchOptions so, ClusterCloudResult& c) {
  so.kmeans.k = c.k;
  const AlphaSearchResult r = search_alpha(points, normals, so);
  if (r.status != AlphaSearchResult::Status::ok) {
    c.status = Status::no_feasible_alpha;
    return;
  }
  c.alpha = r.alpha, c.volume = r.volume, c.evaluations = r.evaluations, c.km = r.clustering;
  c.history = r.history, c.reranked = r.reranked, c.reranked_seeds = r.reranked_seeds;
  if (r.volume_is_full) c.fitted = r.fit.fitted;
}

}  // namespace

ClusterCloudResult cluster_cloud(const std::vector<Eigen::Vector3d>& points,
                                 const std::vector<Eigen::Vector3d>& normals,
                                 const std::vector<std::array<int, 3>>& faces, const ClusterCloudOptions& opt) {
  ClusterCloudResult c;
  c.k = opt.search.kmeans.k;
  if (c.k < 1 || static_cast<std::size_t>(c.k) > points.size()) {
    c.status = Status::k_out_of_range;
    return c;
  }
  AlphaSearchOptions so = opt.search;
  if (!faces.empty()) {  // mesh cloud: the objective encloses every face
    if (so.fit.cover_radius > 0.0) {
      c.status = Status::faces_and_cover_radius;
      return c;
    }
    so.fit.faces = &faces;
  }
  if (!faces.empty() && opt.split_parts) mesh_components(points.size(), faces, &c.parts);
  std::vector<double> weights;  // one part: the whole cloud's area shares
  so.kmeans.weights = nullptr;
  if (opt.area_weights && !faces.empty() && c.parts == 1) {
    weights = mesh_vertex_areas(points, faces);
    so.kmeans.weights = &weights;
  }
  if (opt.k_per_part && c.parts > 1) {
    if (static_cast<std::size_t>(c.k) * c.parts > points.size()) {
      c.status = Status::k_per_part_points;
      return c;
    }
    c.k *= c.parts;
    if (static_cast<std::size_t>(c.k) > kMaxSuperellipsoids) {
      c.status = Status::k_per_part_limit;
      return c;
    }
  }
  if (c.parts > 1) {
    by_parts(points, normals, faces, opt, c);
  } else if (!opt.alpha) {
    searched(points, normals, so, c);
  } else {
    so.kmeans.k = c.k, so.kmeans.alpha = c.alpha = *opt.alpha;
    c.km = normal_kmeans(points, normals, so.kmeans);
  }
  return c;
}

}  // namespace fg

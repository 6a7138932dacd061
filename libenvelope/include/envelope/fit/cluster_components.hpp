// Clustering a mesh cloud made of several separate parts (a sector of adjacent blades) one part
// at a time, so that no cluster, and hence no super-ellipsoid, spans the passage between two
// blades. The paper envelopes one surface; on a sector a k-means over the whole cloud groups
// points of neighbouring blades into one cluster whenever that is shorter, and the
// super-ellipsoid fitted to it closes the passage the robot must enter (free space).
// Parts are the connected components of the face graph (two vertices are connected when they
// share a face). K is split over the parts in proportion to their vertex counts (largest
// remainder, ties to the earlier part; every part gets at least one cluster), and each part is
// clustered on its own: the alpha search of Remark 1 per part (its volume is a sum over parts,
// so the best alpha of each part is the best for the whole), or the given fixed alpha. Labels of
// part c are offset by the clusters of parts 0..c-1. Parts are numbered in order of their
// lowest vertex index. Deterministic: the parts run concurrently, each as search_alpha /
// normal_kmeans would on that part alone, and are gathered in part order (the lowest part's
// error or status is the one reported). search.progress counts finished parts.
#pragma once
#include <Eigen/Core>
#include <array>
#include <vector>

#include "envelope/fit/alpha_search.hpp"
#include "envelope/fit/kmeans.hpp"

namespace fg {

// The part of every vertex (0..C-1, numbered by lowest vertex index); vertices on no face are
// parts of their own. Throws std::invalid_argument for an index outside [0, n).
std::vector<int> mesh_components(std::size_t n, const std::vector<std::array<int, 3>>& faces, int* count = nullptr);

// K clusters over parts of the given sizes (largest remainder of K * size / total, at least 1
// each). Throws std::invalid_argument when K < number of parts or a part is empty.
std::vector<int> split_clusters(int k, const std::vector<long>& sizes);

struct ComponentClusterOptions {
  AlphaSearchOptions search;   // search.kmeans.k is the TOTAL K; search.fit.faces is ignored (set per part)
  bool search_alpha = true;    // false: normal_kmeans at search.kmeans.alpha
  bool area_weights = false;   // k-means weighs each vertex by its area share within its part
};

struct ComponentClusterResult {
  enum class Status { ok, no_feasible_alpha };
  Status status = Status::ok;
  std::vector<int> labels;       // one per vertex, 0..K-1
  std::vector<int> part;         // part of every vertex
  std::vector<int> part_k;       // clusters per part
  std::vector<double> alphas;    // alpha used per part
  std::vector<double> volumes;   // search objective per part (search_alpha), m^3
  double volume = 0.0;           // their sum
  int evaluations = 0;           // summed over parts
  int iterations = 0;            // k-means iterations, summed over parts
  int failed_part = -1;          // the part with no feasible alpha (status no_feasible_alpha)
  // Searched with the re-ranking: every part's full fit of its chosen clusters (fit_cache.hpp
  // digests; those of the whole cloud's clusters when search.rerank_thickness is the whole
  // cloud's t), else empty.
  std::vector<KnownFit> fitted;
};

// points, normals: N x 3 (metres, unit normals); faces: triangles over them (non-empty).
// Throws std::invalid_argument as search_alpha / normal_kmeans do (for the part's sub-cloud) and
// for K < number of parts.
ComponentClusterResult cluster_components(const std::vector<Eigen::Vector3d>& points,
                                          const std::vector<Eigen::Vector3d>& normals,
                                          const std::vector<std::array<int, 3>>& faces,
                                          const ComponentClusterOptions& opt);

}  // namespace fg

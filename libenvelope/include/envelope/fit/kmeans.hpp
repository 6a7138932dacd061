// Normal-weighted k-means of a point cloud with normals (paper eqs. 5, 6).
//   D_il = alpha * theta_il / theta_max + (1 - alpha) * d_il / d_max                  (eq. 5)
//   theta_il = arccos(n_i . nbar_l)   (oriented)   or arccos(|n_i . nbar_l|)   (unoriented)
//   d_il = ||p_i - pbar_l||
// Reading of the max-normalisations: theta_max and d_max are the maxima over ALL points i and
// ALL current centres l (one scale per term and iteration). Normalising per centre l would make
// D_il of different clusters incomparable (a far, wide cluster would look closer), so the
// assignment argmin_l D_il would no longer mean "nearest"; one global scale per term keeps alpha
// a pure trade-off between angle and distance. A zero maximum leaves that term out.
// Centres: pbar_l = mean of the cluster's points; nbar_l = mean normal renormalised (eq. 6,
// oriented), or the principal eigenvector of sum n_i n_i^T (unoriented: both faces of a thin
// blade share a cluster; its sign is fixed so that it points along the cluster's mean normal,
// or the first nonzero component is positive).
// Initialisation: k-means++ on D (seeded mt19937_64, own uniform conversion). Empty clusters are
// re-seeded with the point farthest (largest D to its own centre; lowest index on ties).
// Iterates until no assignment changes and no centre moves more than `tolerance`, or
// `max_iterations` (status iteration_cap; e.g. alpha = 1 with fewer distinct normals than K,
// where re-seeding an empty cluster can only cycle). Deterministic: same inputs and seed give identical labels.
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "geometry/random_stream.hpp"  // uniform01

namespace fg {

enum class NormalMode { oriented, unoriented };

struct KMeansOptions {
  int k = 6;                                   // number of clusters K, 1 <= K <= points
  double alpha = 0.5;                          // weight of the normal term, in [0, 1]
  NormalMode normals = NormalMode::oriented;   // the normal term of eq. 5 with or without the normals' sign
  std::uint64_t seed = 1;                      // k-means++ seed
  int max_iterations = 300;                    // iteration cap
  double tolerance = 0.0;                      // centre movement (m) and normal change below which it stops
  // Speed only (results are identical either way): while N K <= pair_budget, k-means++ keeps a
  // column of distances, cosines and arccos bounds per centre and the iterations keep per-centre
  // (Elkan) bounds, 5 and 2 doubles per pair; beyond it they evaluate afresh (Hamerly bound only).
  std::size_t pair_budget = 4'000'000;
  // Point weights (not owned; nullptr = every point weighs 1): k-means of a weighted cloud, e.g.
  // a mesh cloud's vertices with their share of the surface area (mesh_vertex_areas), so that a
  // mesh's uneven vertex density does not pull the clusters (a uniform surface sample has none).
  // Centres and normals become weighted means (eq. 6 with weights), k-means++ draws its first
  // centre with probability proportional to w and the next ones to w D^2. Finite and > 0 each.
  // Not the paper's (its k-means runs on uniform samples); fg-cluster --weights area.
  const std::vector<double>* weights = nullptr;
};

struct KMeansResult {
  enum class Status { converged, iteration_cap };
  Status status = Status::converged;
  std::vector<int> labels;                 // one per point, 0..K-1
  std::vector<Eigen::Vector3d> centers;    // pbar_l, metres
  std::vector<Eigen::Vector3d> normals;    // nbar_l, unit
  std::vector<long> sizes;                 // m_l
  int iterations = 0;
};

// points: N x 3 (metres, base frame); normals: N unit vectors. Throws std::invalid_argument for
// N == 0, sizes that differ, K < 1 or K > N, alpha outside [0, 1].
KMeansResult normal_kmeans(const std::vector<Eigen::Vector3d>& points,
                           const std::vector<Eigen::Vector3d>& normals, const KMeansOptions& opt = {});

// Each vertex's share of the mesh's area: a third of the area of every triangle that uses it.
// A vertex that no triangle of positive area uses gets the smallest positive share (1 when
// there is none), so every weight is > 0. faces index into `points`.
std::vector<double> mesh_vertex_areas(const std::vector<Eigen::Vector3d>& points,
                                      const std::vector<std::array<int, 3>>& faces);

// The angle term of eq. 5 for one point and one centre normal (radians, clamped arccos).
double normal_angle(const Eigen::Vector3d& n, const Eigen::Vector3d& nbar, NormalMode mode);


}  // namespace fg

// Normals for a raw point cloud (a scan without normals): k-nearest-neighbour PCA, then one
// consistent orientation per connected part of the kNN graph.
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace fg {

struct NormalEstimationOptions {
  int knn = 16;  // --knn: neighbours per point for the PCA plane and the orientation graph (>= 3)
};

struct NormalEstimationResult {
  std::vector<Eigen::Vector3d> normals;  // one unit normal per input point
  std::size_t components = 0;            // connected parts of the symmetric kNN graph
};

// points: N x 3, metres, world frame, N >= 3. Each normal is the smallest-eigenvalue direction
// of the covariance of the point's knn neighbourhood (PCL NormalEstimation on a k-d tree).
// Orientation: along a minimum spanning tree of the kNN graph each normal is flipped to agree
// with its tree parent's, compared after reflecting it in the plane bisecting the link (exact on
// curved patches, right at sharp edges and across thin plates, unlike the plain n_i . n_j of
// Hoppe et al. 1992); the tree weight is 1 - |that agreement|. Then, per
// component, all are flipped if most point towards the component's centroid (closed scans end
// up outward). Deterministic. Throws std::invalid_argument for N < 3 or knn < 3, InputError-free
// (a point whose neighbourhood is degenerate gets std::invalid_argument naming its index).
NormalEstimationResult estimate_normals(const std::vector<Eigen::Vector3d>& points,
                                        const NormalEstimationOptions& opt = {});

}  // namespace fg

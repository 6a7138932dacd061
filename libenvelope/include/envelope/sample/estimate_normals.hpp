// Normals for a raw point cloud (a scan without normals): robust k-nearest-neighbour planes,
// then an outward orientation that holds on thin blades (both faces within one neighbourhood).
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace fg {

struct NormalEstimationOptions {
  int knn = 16;  // --knn: neighbours per point for the plane and the orientation graph (>= 3)
  // A neighbour lies in a point's plane when seen from the point under less than this angle
  // (degrees, in (0, 90)). Tight because sampled surfaces are exact; raise it for noisy scans
  // (noise sigma / point spacing, in radians, is the scale).
  double plane_angle_deg = 5.0;
};

struct NormalEstimationResult {
  std::vector<Eigen::Vector3d> normals;  // one unit normal per input point
  std::size_t components = 0;            // connected parts of the orientation graph
  std::vector<std::uint32_t> component;  // per point: its part, 0 .. components - 1
};

// points: N x 3, metres, any frame, N >= 3. Returns one unit normal per point, in input order.
//
// Plane: among the knn nearest (PCL k-d tree), the plane through the point and two of its 8
// nearest that holds the most neighbours within plane_angle_deg (on a plate thinner than the
// neighbourhood that is the point's own face), refined twice by PCA (PCL eigen33) of those
// neighbours. At a nose (a leading or trailing edge sharper than the sampling: fewer than 40% of
// the neighbours in any plane and the point 0.3 neighbourhood radii from their mean) the normal
// is the direction from that mean to the point instead.
//
// Orientation: (1) links join neighbour pairs that fit one smooth sheet, 1 - |a_ij| <= 0.01 with
// a_ij = n_i . (n_j reflected in the plane bisecting the link) (exactly 1 on any circle through
// both points; a link across a thin plate fails it); signs follow a minimum spanning tree of
// weight 1 - |a_ij| per connected part (Hoppe et al. 1992 with the reflected agreement).
// (2) Evidence per point: rays along +n and -n against the cloud's splats (discs of the k-th
// neighbour distance): a ray that leaves the cloud started outside; the side the point bulges
// out of its neighbourhood (convex bends, thin plates). Each part is flipped to the sign most of
// its evidence favours; then once more with rays that first hit another, already oriented part
// (its front: started outside; its back: inside), which orients blades that face each other in
// a sector. (3) Three Jacobi sweeps: each point takes the sign its links and its evidence favour.
//
// Measured on the bundled blades (estimate_normals_test): >= 99.6% of the normals oriented like
// the mesh at 100k points, >= 99% at 20k except the sparse cascade (98.93%).
// Deterministic (parallel only where results are per point). Throws std::invalid_argument for
// N < 3, knn < 3, a plane angle outside (0, 90), or a point whose neighbourhood is degenerate
// (all its neighbours coincide or are collinear; the message names its index).
NormalEstimationResult estimate_normals(const std::vector<Eigen::Vector3d>& points,
                                        const NormalEstimationOptions& opt = {});

}  // namespace fg

// The free space a robot gets between neighbouring blades of a cascade (the paper's
// "operational space", measured directly). World frame, metres.
// Blades are the connected components of the mesh (triangles sharing vertices), numbered in
// order of their first triangle. Each super-ellipsoid belongs to the blade with most mesh
// vertices inside it (ties: lower blade; none: the blade of the vertex nearest its centre).
// Passages: from sample points on each blade (triangle centroids, evenly strided, at most
// max_rays_per_blade), a ray along the outward normal (flipped per blade when its signed
// volume is negative) to the first mesh hit (Embree); when that hit is a neighbouring blade
// (passages.hpp: nothing stands between the two where they are closest) the ray crosses the
// passage between the two: true gap = hit distance, free gap = the part of the ray outside every
// super-ellipsoid (exact intervals); rays that reach a farther blade (past a neighbour's end)
// are not counted. Per passage (neighbouring pair): minimum, 5th percentile and median of free
// gap and of free/true, where the least free gap's ray runs, and the narrowest gap
// (measure_passages: the closest points of the two blades, and the envelope's gap there).
// Clearance: for every pair of super-ellipsoids of different blades, the exact distance
// (superellipsoid_clearance, GJK); per blade pair the minimum, 0 when they intersect.
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "envelope/core/mesh.hpp"
#include "geometry/superellipsoid.hpp"

namespace fg {

struct FreeSpaceOptions {
  std::size_t max_rays_per_blade = 4000;
  double max_gap = 0.0;  // metres, longest ray; 0: the mesh box diagonal (no gap inside the box is longer)
};

struct PassageStats {
  std::size_t blade_a = 0, blade_b = 0;  // blade_a < blade_b
  std::size_t rays = 0;
  double true_min = 0, true_median = 0;
  double free_min = 0, free_p5 = 0, free_median = 0;
  double ratio_min = 0, ratio_p5 = 0, ratio_median = 0;
  Eigen::Vector3d free_min_from = Eigen::Vector3d::Zero(), free_min_to = Eigen::Vector3d::Zero();  // that ray's ends
  Eigen::Vector3d narrowest_a = Eigen::Vector3d::Zero(), narrowest_b = Eigen::Vector3d::Zero();    // on each blade
  double narrowest_width = 0, narrowest_envelope_gap = 0;  // metres
};

struct BladeClearance {
  std::size_t blade_a = 0, blade_b = 0;
  std::size_t superellipsoid_a = 0, superellipsoid_b = 0;  // the closest pair
  double distance = 0.0;  // metres, 0 when intersecting
  bool intersecting = false;
};

struct FreeSpaceResult {
  std::size_t blades = 0;
  std::vector<std::size_t> superellipsoid_blade;  // per super-ellipsoid
  std::vector<PassageStats> passages;             // ordered by (blade_a, blade_b)
  std::vector<BladeClearance> clearances;         // per blade pair with super-ellipsoids, ordered
  bool has_clearance = false;                     // at least two blades with super-ellipsoids
  double min_clearance = 0.0;                     // over all pairs (valid when has_clearance)
};

// Blade (component) index of every triangle, and the count.
std::vector<std::size_t> mesh_components_by_triangle(const TriangleMesh& mesh, std::size_t* count = nullptr);

// Throws std::invalid_argument for an empty mesh or envelope.
FreeSpaceResult measure_free_space(const TriangleMesh& mesh, const std::vector<SuperEllipsoid>& envelope,
                                   const FreeSpaceOptions& opt = {});

}  // namespace fg

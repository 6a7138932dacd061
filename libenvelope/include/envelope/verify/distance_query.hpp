// Distances a user asks for before planning, in metres and the world frame: from a point or a
// segment (an endoscope's shaft) to the blade mesh (exact, mesh_distance.hpp) and to each
// super-ellipsoid of the envelope (true Euclidean distance between the solids: GJK,
// geometry/clearance.hpp, against a probe that holds the query: a sphere of radius 1e-12 m
// around a point, an ellipsoid of semi-axes (L/2, 1e-12, 1e-12) m around a segment of length L;
// the probe contains the query and lies within 1e-12 m of it, so lower_bound <= the true
// distance <= distance + 1e-12).
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "envelope/verify/mesh_distance.hpp"
#include "geometry/superellipsoid.hpp"
#include "geometry/triangle_mesh.hpp"

namespace fg {

struct SuperellipsoidDistance {
  std::size_t superellipsoid = 0;
  bool inside = false;       // the query meets the solid (distance 0)
  double distance = 0.0;     // metres, converged to 1e-12 (upper bound, less the probe's 1e-12)
  double lower_bound = 0.0;  // metres, certified: <= the true distance
  Eigen::Vector3d on_query = Eigen::Vector3d::Zero();     // closest point of the query
  Eigen::Vector3d on_envelope = Eigen::Vector3d::Zero();  // closest point of the solid
  bool converged = true;  // false: GJK's iteration cap (distance is then an upper bound only)
};

struct DistanceQueryResult {
  MeshDistance mesh;
  std::size_t mesh_blade = 0;                           // the mesh component holding mesh.on_mesh
  std::vector<SuperellipsoidDistance> superellipsoids;  // one per super-ellipsoid, in order
  std::size_t nearest = 0;                              // index of the smallest distance
};

// p0 == p1: a point. Throws std::invalid_argument for a mesh without triangles, an empty envelope
// or non-finite coordinates.
DistanceQueryResult query_distances(const TriangleMesh& mesh, const std::vector<SuperEllipsoid>& envelope,
                                    const Eigen::Vector3d& p0, const Eigen::Vector3d& p1);

// One super-ellipsoid's distance as above.
SuperellipsoidDistance superellipsoid_distance(const SuperEllipsoid& s, const Eigen::Vector3d& p0,
                                               const Eigen::Vector3d& p1);

}  // namespace fg

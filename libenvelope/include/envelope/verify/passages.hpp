// The passages between neighbouring blades of a mesh, in metres and the world frame: where each
// is narrowest, how much of that gap the envelope leaves free, and a centreline through it.
// Blades are the mesh's connected components (mesh_components_by_triangle, free_space.hpp).
// Narrowest gap of two blades: the closest pair of points, one on each blade (exact
// point-triangle distances, alternating from the 8 closest vertex pairs until neither point
// moves by more than 1e-12 m, at most 20 rounds on the triangles near the start, then one round
// on the whole blades; a local minimum of the exact distance, the global one when the blades'
// closest region holds one of those vertex pairs). Pairs run in parallel, deterministically.
// Neighbouring blades: two blades whose narrowest-gap ball (the ball with that segment as its
// diameter) holds no point of a third blade (the Gabriel rule): nothing stands between them
// where they are closest. In a sector of N blades in a row these are the N - 1 adjacent pairs.
// Centreline of a passage (stations > 0): the gap direction u (a to b at the narrowest gap), the
// axis e (the given one, or the principal direction of both blades' vertices, each made
// orthogonal to u), stations at evenly spaced planes orthogonal to e across the extent both
// blades share along e; on each plane the point m equidistant from both blades (8 rounds of
// m <- midpoint of its closest points on a and b, kept on the plane, starting from the previous
// station; then the root of |m - a| - |m - b| along the in-plane gap direction, to 1e-12 m). A station
// belongs to the passage when its closest points lie on opposite sides of m (angle between them > 120
// degrees); the centreline is the run of such stations around the narrowest gap, ordered along e.
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "geometry/superellipsoid.hpp"
#include "geometry/triangle_mesh.hpp"

namespace fg {

struct PassageOptions {
  int centreline_stations = 0;                     // 0: no centreline
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();  // centreline direction; zero: principal
};

struct CentrelinePoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // m, the station's midpoint
  Eigen::Vector3d on_a = Eigen::Vector3d::Zero();   // closest point of blade a
  Eigen::Vector3d on_b = Eigen::Vector3d::Zero();   // closest point of blade b
  double width = 0.0;                               // |on_a - m| + |m - on_b|, metres
  double clearance = 0.0;           // min(|on_a - m|, |on_b - m|): the largest ball at m touching no blade
  double envelope_clearance = 0.0;  // distance from m to the envelope (lower bound, metres; 0 inside)
  double envelope_width = 0.0;      // length of [on_a, on_b] outside every super-ellipsoid
};

struct Passage {
  std::size_t blade_a = 0, blade_b = 0;  // blade_a < blade_b
  Eigen::Vector3d narrowest_a = Eigen::Vector3d::Zero(), narrowest_b = Eigen::Vector3d::Zero();
  double width = 0.0;                              // |narrowest_b - narrowest_a|, metres
  double envelope_gap = 0.0;                       // length of that segment outside every super-ellipsoid
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();  // the centreline's direction e (unit)
  std::vector<CentrelinePoint> centreline;         // ordered along axis
};

struct PassagesResult {
  std::size_t blades = 0;
  std::vector<Passage> passages;  // neighbouring pairs, ordered by (blade_a, blade_b)
};

// Throws std::invalid_argument for a mesh without triangles. envelope may be empty (no envelope
// figures then: envelope_gap and envelope_width are the true widths, envelope_clearance 0).
PassagesResult measure_passages(const TriangleMesh& mesh, const std::vector<SuperEllipsoid>& envelope,
                                const PassageOptions& opt = {});

}  // namespace fg

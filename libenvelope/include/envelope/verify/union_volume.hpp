// Volume of the union of an envelope's super-ellipsoids, overlaps counted once.
// Three grids of parallel rays, along x, y and z, through the centres of square cells of side h
// covering the envelope's bounding box; along each ray the union of the exact inside intervals
// (Embree user geometry, RayScene::envelope_intervals) is summed, times h^2 (midpoint rule).
// The three estimates are averaged. World frame; m^3.
// error_bound = spread + boundary_bound / 2: the spread (max - min) of the three estimates plus
// half the silhouette term (cells whose hit/miss differs from a 4-neighbour's, times the largest
// chord among them, times h^2; the midpoint rule errs only there for a smooth union). It is an
// error estimate, not a proof.
#pragma once
#include <array>
#include <cstddef>
#include <vector>

#include "geometry/superellipsoid.hpp"

namespace fg {

struct UnionVolumeOptions {
  int resolution = 256;  // cells along the longest side of the bounding box (>= 8)
};

struct UnionVolumeResult {
  double volume = 0.0;                    // mean of the three estimates, m^3
  std::array<double, 3> estimates{};      // along x, y, z
  double spread = 0.0;                    // max - min of the estimates
  double boundary_bound = 0.0;            // silhouette-cell term (max over the directions)
  double error_bound = 0.0;               // spread + boundary_bound / 2, m^3 (an estimate)
  double cell_size = 0.0;                 // h, metres
  std::size_t rays = 0;                   // total rays cast
};

// Throws std::invalid_argument for an empty envelope or resolution < 8.
UnionVolumeResult union_volume(const std::vector<SuperEllipsoid>& envelope, const UnionVolumeOptions& opt = {});

}  // namespace fg

// Is the whole blade surface inside the envelope (the union of super-ellipsoids)?
// Mesh and envelope in the world frame, metres.
// 1. Certified part (a proof): a triangle whose three vertices have sigma <= -certify_margin in
//    one super-ellipsoid lies inside it, because the solid is convex (n >= 1/2).
// 2. Every other triangle is split into k x k congruent sub-triangles (k from sample_spacing);
//    one point per sub-triangle, uniform inside it from a generator seeded by (seed, triangle),
//    is tested against the union (sigma <= 0 in some super-ellipsoid); each stands for 1/k^2 of
//    the triangle's area. Its three edges are traced exactly (intersect_ray_superellipsoid):
//    the union of inside intervals must cover the whole edge; a gap longer than gap_tolerance
//    is a point outside.
// Outside distance of a point p: over all super-ellipsoids, the smallest distance from p to the
// solid along its inward gradient direction (exact ray intersector) or towards its centre
// (closed form), whichever is shorter; the super-ellipsoid attaining it is the "nearest". Per
// triangle it is evaluated at the 4 outside samples farthest by the centre-ray distance and at
// edge-gap midpoints (so the worst point is a close estimate, not a maximum over every sample).
// Uncovered triangles (sharing vertices) are grouped into regions.
// Tolerance (the input's own precision, envelope/core/placement.hpp coordinate_precision): a
// sample or edge point outside every super-ellipsoid still counts as inside when its distance
// to one of them (the shorter of the centre ray and the inward-gradient ray, an upper bound on
// the true distance) is at most `tolerance`. With tolerance t > 0, complete means: no sampled
// point lies farther than t from the envelope (the file's rounding moves a vertex by at most t,
// so the surface the file's writer meant is then covered as sampled). 0: the plain test.
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "envelope/core/mesh.hpp"
#include "geometry/superellipsoid.hpp"

namespace fg {

struct CoverageOptions {
  double sample_spacing = 0.0;   // metres between samples; 0: sqrt(mesh area / auto_samples)
  std::size_t auto_samples = 200000;  // about half the samples if no triangle were certified
  int min_subdivisions = 4;      // k >= this (16 samples per uncertified triangle)
  int max_subdivisions = 64;     // k <= this
  double certify_margin = 1e-9;  // vertex sigma <= -margin certifies (rounding margin)
  double gap_tolerance = 1e-9;   // metres: edge gaps shorter than this are rounding
  std::size_t max_regions = 20;  // regions listed (largest outside distance first)
  std::size_t max_region_triangles = 50;  // triangle ids listed per region
  std::uint64_t seed = 1;
  double tolerance = 0.0;        // metres (above); 0: a point must have sigma <= 0
};

struct UncoveredRegion {
  std::vector<std::size_t> triangles;  // ids (capped at max_region_triangles, ascending)
  std::size_t triangle_count = 0;      // all of them
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // area-weighted, of the triangles
  double area_outside = 0.0;           // m^2 (sample estimate)
  double max_outside = 0.0;            // metres
  Eigen::Vector3d worst_point = Eigen::Vector3d::Zero();
};

struct CoverageResult {
  std::size_t triangles = 0, certified_triangles = 0, sampled_triangles = 0, uncovered_triangles = 0;
  std::size_t samples = 0, samples_outside = 0, edge_gaps = 0;
  std::size_t within_tolerance = 0;  // sample and edge points counted inside by the tolerance only
  double tolerance = 0.0;            // the tolerance used, metres
  double total_area = 0.0;          // m^2
  double certified_fraction = 0.0;  // of total area, proven inside
  double covered_fraction = 0.0;    // certified + sampled inside, of total area
  bool complete = false;            // no sample outside and no edge gap
  double worst_outside = 0.0;       // metres (0 when complete)
  Eigen::Vector3d worst_point = Eigen::Vector3d::Zero();
  int worst_superellipsoid = -1;    // nearest super-ellipsoid to the worst point
  std::vector<UncoveredRegion> regions;  // capped at max_regions
  std::size_t region_count = 0;          // all of them
};

// Throws std::invalid_argument for an empty mesh or envelope.
CoverageResult verify_coverage(const TriangleMesh& mesh, const std::vector<SuperEllipsoid>& envelope,
                               const CoverageOptions& opt = {});

// The outside distance to one super-ellipsoid (p outside it), an upper bound on the true one.
double superellipsoid_outside_distance(const Eigen::Vector3d& p, const SuperEllipsoid& s);

// The outside distance above (0 when p is inside some super-ellipsoid); nearest gets the index.
double outside_distance(const Eigen::Vector3d& p, const std::vector<SuperEllipsoid>& envelope, int* nearest = nullptr);

}  // namespace fg

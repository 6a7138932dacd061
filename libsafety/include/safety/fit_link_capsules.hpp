// Capsules that enclose a link's triangle mesh: every vertex and every triangle, certified by
// construction, with the union of the capsules kept small.
//
// Input: the mesh in one frame (metres): vertices (N x 3) and triangles (index triples into
// vertices). Output: k capsules (segment [a, b] plus radius, same frame) and, per triangle, the
// capsule that holds it.
//
// Guarantee (the certificate): for every triangle t and each of its three corners v,
//   distance(v, segment(capsules[c].a, capsules[c].b)) + allowance <= capsules[c].radius,
// c = triangle_capsule[t]. A capsule is convex (a segment's distance function is convex), so a
// triangle whose three corners lie in one capsule lies in it entirely: every point of every
// triangle is inside the union, with at least `allowance` to spare at the corners. Each
// triangle is assigned to ONE capsule that holds all three corners; corners shared by
// triangles of different capsules are inside each of them. The guarantee is checked on the
// final, rounded numbers: endpoints are rounded to multiples of `grid` first, then each radius
// is the largest corner distance of its triangles plus `allowance`, rounded up to a multiple of
// `grid` (so a table printed with the grid's decimals keeps the certificate).
//
// Objective: a small union volume. One capsule: derivative-free local search (NLopt Sbplx) over
// (a, b) with r = the largest distance and volume pi r^2 |b - a| + 4/3 pi r^3, from starts along
// the principal axes, on a growing subset of the points (the points farthest outside are added
// until none is outside: the result is that of the full set). k > 1: one more capsule at a
// time - a group of triangles is cut in two by a plane (normals from the group's principal
// axes, at quantiles of its triangle centroids), both halves refitted, and the cut whose union
// volume (midpoint rule on a grid of 1/80 of the mesh's extent) is smallest is kept; then every
// triangle moves to the capsule it lies deepest in, and the capsules are refitted, while the
// union shrinks. A local optimum: the certificate holds whatever the optimiser does; the volume
// is not proven minimal. No randomness: the same input gives the same output.
#pragma once
#include <Eigen/Core>
#include <array>
#include <vector>

namespace fg {

struct LinkCapsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();  // m
  double radius = 0.0;                                                       // m
};

struct CapsuleFitOptions {
  int capsules = 1;          // k, 1..8
  double allowance = 1e-4;   // m, >= 0: corners at least this far inside (see above)
  double grid = 1e-4;        // m, > 0: endpoints and radii are multiples of it
};

struct CapsuleFitResult {
  std::vector<LinkCapsule> capsules;  // k, ordered by decreasing volume
  std::vector<int> triangle_capsule;  // per triangle: the index of the capsule holding it
  double volume_sum = 0.0;            // m^3, sum of the capsules' volumes (overlaps counted twice)
};

// Throws std::invalid_argument on an empty mesh, a non-finite vertex, an index out of range,
// or options outside the ranges above.
CapsuleFitResult fit_link_capsules(const std::vector<Eigen::Vector3d>& vertices,
                                   const std::vector<std::array<int, 3>>& triangles,
                                   const CapsuleFitOptions& opt = {});

// pi r^2 |b - a| + 4/3 pi r^3 (m^3).
double capsule_volume(const LinkCapsule& c);

// Volume (m^3) of the union of the capsules, by the midpoint rule on a cubic grid of `spacing`
// (m, > 0) over their bounding box: the count of cell centres inside any capsule times
// spacing^3 (the error shrinks with spacing; about surface area x spacing / 2 at most).
double capsule_union_volume(const std::vector<LinkCapsule>& capsules, double spacing);

}  // namespace fg

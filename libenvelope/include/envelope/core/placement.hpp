// Placing envelopes and measuring a mesh file's own precision, in the one world frame
// (formats/README.md "Units and frames"; formats/mesh_source.hpp: Placement, world = T * (scale * file)).
#pragma once
#include <vector>

#include "formats/envelope_json.hpp"
#include "formats/mesh_source.hpp"
#include "geometry/superellipsoid.hpp"
#include "geometry/triangle_mesh.hpp"

namespace fg {

// The super-ellipsoid that holds exactly the placed points of s: a point p is inside s iff
// T * (scale * p) is inside the result. centre T * (scale * c), rotation R_T * R (columns: the
// placed axes), semi-axes scale * (a, b, c), exponent n unchanged (volume x scale^3).
// p must be valid (validate_placement); the rotation is orthonormal to R_T's and R's tolerances.
SuperEllipsoid place_superellipsoid(const SuperEllipsoid& s, const Placement& p);

// The mesh with every vertex placed by p: T * (scale * v), the same operations as the mesh
// loader's (mesh.hpp MeshLoadOptions); triangles unchanged. p must be valid.
TriangleMesh place_mesh(const TriangleMesh& mesh, const Placement& p);

// The placement "first a, then b": b applied to a's result (scale b.s * a.s, rotation
// R_b R_a, translation b.s R_b t_a + t_b).
Placement compose_placements(const Placement& a, const Placement& b);

// Every record of env placed by p (centre, rotation, semi-axes, volume; other keys kept),
// total_volume recomputed as the sum of the records', and the "source" key's placement
// composed with p (added as {"mesh": "(unknown)", ...} when env has none). Throws InputError
// for an invalid p (naming `what`) and a malformed source key.
EnvelopeFile place_envelope(const EnvelopeFile& env, const Placement& p, const std::string& name);

// How far a vertex of a mesh, as its file stores it, may lie from the point its writer meant:
// the file's number format rounds each coordinate x to within u |x| (u the unit roundoff,
// round to nearest), so a vertex moves at most u |v| (Euclidean; 2^-149 more per coordinate for
// float32 subnormals), and after --scale S and a rigid --transform at most S times that.
struct CoordinatePrecision {
  bool float32 = false;        // every coordinate of the file is exactly a float (binary STL, float PLY)
  double unit_roundoff = 0.0;  // 2^-24 (float32) or 2^-53 (double)
  double max_norm = 0.0;       // max |v| over the file's vertices, file units
  double bound = 0.0;          // metres in the world frame: scale * (u * max_norm + sqrt(3) * tiny)
};
// file_mesh: the mesh as read with no placement (load_mesh(path) with default options).
CoordinatePrecision coordinate_precision(const TriangleMesh& file_mesh, double scale);

}  // namespace fg

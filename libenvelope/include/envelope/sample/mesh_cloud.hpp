// The mesh cloud (fg-sample --mesh-vertices): the mesh's own welded vertices with outward unit
// vertex normals, carrying the triangles as PLY faces. fit_envelope (faces option) then makes
// each triangle's owner cluster enclose its three vertices, so the envelope holds every triangle
// exactly (super-ellipsoids with n >= 1/2 are convex) with no cover margin and few points.
#pragma once
#include <string>
#include <vector>

#include "envelope/core/mesh.hpp"
#include "formats/ply.hpp"

namespace fg {

// Work bound: splitting to max_edge may make at most this many triangles (InputError
// beyond it, before any splitting when the area alone already needs more).
inline constexpr std::size_t kMaxSplitTriangles = 4'000'000;

struct MeshCloudOptions {
  // Split triangles at edge midpoints until no edge is longer than this (m); 0 = no splitting.
  // Splits depend only on the edge, so both triangles of an edge split it at the same new
  // vertex and a closed mesh stays closed. Gives k-means an even density and makes triangles
  // that straddle clusters small.
  double max_edge = 0.0;
  // > 0 (with max_edge 0): split to this fraction of the bounding-box diagonal of the triangles'
  // corners instead (fg-sample's default, 0.02: about 2 mm on the 98 mm rotor37 blade); the
  // length used is the one written in the comment.
  double max_edge_fraction = 0.0;
  bool orient = true;  // orient_outward on a copy first (closed components; as sample_mesh does)
};

struct MeshCloudResult {
  PointCloud cloud;                   // points, unit normals, faces, provenance comments
  std::size_t input_triangles = 0;
  std::size_t triangles_flipped = 0;  // by orient_outward
  MeshTopology topology;              // of the input mesh (before orientation)
  int passes = 0;                     // subdivision passes run
};

// mesh: world frame, metres. Vertices are welded by exact position (bit-identical coordinates;
// load_mesh already merges STL's repeated corners), triangles that become degenerate and
// unreferenced vertices are dropped, then the mesh is oriented and subdivided. Vertex normal:
// sum over incident triangles of (corner angle x unit face normal), normalised (Thuermer-Wuethrich
// angle weights); if that sum vanishes (a knife edge whose faces cancel) the area-weighted sum,
// else the normal of the vertex's first incident triangle. Subdivision pass: mark every edge
// longer than max_edge, then mark all three edges of any triangle with two or more marked
// (closure, so a pass only bisects a triangle through its one long edge, whose median is then
// <= max_edge, or splits it into four similar halves); new vertices numbered in first-use order
// over the triangles; passes repeat until no edge is longer (the longest edge halves per pass).
// Comments: "fghocbf sampler mesh-vertices max_edge <L>", "fghocbf faces <F>". Throws
// std::invalid_argument for max_edge or max_edge_fraction < 0 or non-finite, both > 0, and for a
// mesh with no triangles.
MeshCloudResult mesh_cloud(const TriangleMesh& mesh, const MeshCloudOptions& opt = {});

// fg-sample's mesh mode: loads path (any format assimp reads; "-" or "" is stdin, format
// sniffed) with load, then mesh_cloud. A PLY without faces is refused (InputError "<file>: no
// faces: --mesh-vertices needs a triangle mesh"). warnings: open or inconsistently wound mesh.
MeshCloudResult mesh_cloud_from_file(const std::string& path, const MeshLoadOptions& load,
                                     const MeshCloudOptions& opt, std::vector<std::string>* warnings = nullptr);

}  // namespace fg

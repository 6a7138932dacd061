// The whole of fg-sample as a library call: read a mesh (or a raw point cloud) from a file or
// stdin, place it in the world frame, and return the cloud with normals to write.
#pragma once
#include <string>
#include <vector>

#include "envelope/sample/estimate_normals.hpp"
#include "envelope/sample/mesh_cloud.hpp"
#include "envelope/core/mesh.hpp"
#include "envelope/sample/sample_mesh.hpp"
#include "formats/ply.hpp"

namespace fg {

struct SurfaceSampleOptions {
  MeshLoadOptions load;              // --scale, --transform (applied to meshes and clouds)
  SampleOptions sample;              // mode, counts, seed (see sample_mesh.hpp)
  NormalEstimationOptions normals;   // raw clouds only (--knn)
  // A mesh input becomes the mesh cloud (mesh_cloud.hpp: its welded vertices carrying its
  // triangles as faces, `mesh` options) instead of being sampled (fg-sample's default); a raw
  // cloud is read as without it. `sample.mode` is then not used for meshes.
  bool mesh_cloud = false;
  MeshCloudOptions mesh;
};

struct SurfaceSampleResult {
  PointCloud cloud;                 // world frame, metres, unit normals, provenance comments
  bool from_point_cloud = false;    // the input was a PLY without faces: points kept as they are
  std::size_t input_triangles = 0;
  double cover_radius = 0.0;        // cover mode only
  bool mesh_cloud = false;          // the mesh cloud was made (faces carried in `cloud`)
  MeshTopology topology;            // of the input mesh
  std::size_t triangles_flipped = 0;
  std::vector<std::string> warnings;  // for the tool to print (open mesh, inconsistent winding)
};

// path: a mesh file in any format assimp reads, or "-" / "" for stdin (format sniffed). A PLY
// whose header has no `element face` (or zero faces) is a point cloud: its points are placed
// by load and get normals estimated with estimate_normals (or keep their own nx ny nz if the
// file has them, rotated by the transform). Throws InputError ("<file>: <element>: <what>")
// for unreadable input and std::invalid_argument for bad options.
SurfaceSampleResult sample_surface(const std::string& path, const SurfaceSampleOptions& opt = {});

// The warning for an open mesh of the mesh cloud ("<name>: mesh is open (B boundary, N
// non-manifold edges): normals follow the file's winding[, which is inconsistent on I edges]").
std::string open_mesh_warning(const std::string& name, const MeshTopology& t);

// True when bytes are a PLY file whose header declares no faces (a point cloud).
bool is_point_cloud_ply(const std::string& bytes);

}  // namespace fg

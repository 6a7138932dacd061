// Triangle meshes: loading through assimp, writing, and the properties tests and verification
// need (closed, consistently oriented, signed volume, area).
#pragma once
#include <functional>
#include <iosfwd>
#include <Eigen/Core>
#include <string>
#include <vector>

namespace fg {

// An indexed triangle mesh in the world (Franka base) frame, metres. Vertices are shared
// (merged by exact position on load), so topology queries work on STL input too.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;  // counter-clockwise seen from outside when oriented

  std::size_t num_vertices() const { return vertices.size(); }
  std::size_t num_triangles() const { return triangles.size(); }
  Eigen::Vector3d normal(std::size_t t) const;  // unit face normal by winding (0 if degenerate)
  double area(std::size_t t) const;
  double total_area() const;
};

struct MeshLoadOptions {
  double scale = 1.0;                                          // --scale (e.g. 0.001 for mm)
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();     // --transform, applied after scale
};

// Reads any format assimp reads (STL, OBJ, PLY, OFF, glTF, ...). path "-" reads stdin (format
// sniffed from content). Triangulates, merges identical vertices, drops degenerate triangles.
// Throws InputError with the file name for unreadable/empty meshes.
TriangleMesh load_mesh(const std::string& path, const MeshLoadOptions& opt = {});
TriangleMesh load_mesh_from_memory(const std::string& bytes, const std::string& name,
                                   const MeshLoadOptions& opt = {});

// Writes STL (binary), OBJ, PLY or glTF/GLB chosen by the extension of path (or `format`
// as an assimp export id: "stlb", "obj", "plyb", "glb2"); "-" writes to stdout (format needed).
// Refuses (InputError) to write over any of `inputs` (formats/io.hpp OutputSet).
void save_mesh(const TriangleMesh& mesh, const std::string& path, const std::string& format = "",
               const std::vector<std::string>& inputs = {});
// The same bytes as a writer for an OutputSet, so a mesh commits together with a run's other
// outputs; the export runs (and may throw) here, before anything is written.
std::function<void(std::ostream&)> mesh_writer(const TriangleMesh& mesh, const std::string& path,
                                               const std::string& format = "");

struct MeshTopology {
  std::size_t boundary_edges = 0;      // edges used by one triangle
  std::size_t nonmanifold_edges = 0;   // edges used by more than two
  std::size_t inconsistent_edges = 0;  // edges whose two triangles traverse them the same way
  std::size_t components = 0;          // connected components (by shared edges)
  bool closed() const { return boundary_edges == 0 && nonmanifold_edges == 0; }
  bool oriented() const { return closed() && inconsistent_edges == 0; }
};
MeshTopology mesh_topology(const TriangleMesh& mesh);

// Signed volume by the divergence theorem (positive for an outward-oriented closed mesh).
double signed_volume(const TriangleMesh& mesh);

// Reorients triangles so that each closed component has outward normals (consistent winding by
// BFS over edges, then flipped if its signed volume is negative). Returns triangles flipped.
std::size_t orient_outward(TriangleMesh& mesh);

}  // namespace fg

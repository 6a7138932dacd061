// The one triangle mesh type, and the properties tests and verification need (closed,
// consistently oriented, signed volume, area, connected components). Eigen only; files are
// read and written by envelope/mesh.hpp.
#pragma once
#include <Eigen/Core>
#include <cstddef>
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

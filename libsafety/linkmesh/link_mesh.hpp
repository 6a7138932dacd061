// The Franka's link meshes as franka_description ships them (COLLADA .dae, metres, Z_UP, one
// node matrix per part), in the URDF link frame: what the capsule fitter and its certificate
// test read. Links to assimp and CGAL; libsafety itself does not.
#pragma once
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace fg {

struct LinkMesh {
  std::vector<Eigen::Vector3d> vertices;         // m, link frame; distinct positions
  std::vector<std::array<int, 3>> triangles;     // indices into vertices
};

// Reads a mesh file with assimp, applying every node's matrix down the node tree, and NOT the
// up-axis change to Y_UP that assimp's COLLADA importer adds at the root (the file's Z_UP
// coordinates are the link frame's). Vertices at the same position are merged; every face of
// 3 corners is kept (those with a repeated corner too: they are still surface).
// Throws std::runtime_error naming the file when it cannot be read or has no triangles.
LinkMesh read_link_mesh(const std::string& path);

// Volume (m^3) of the convex hull of the points (CGAL, exact predicates); 0 for fewer than 4
// points or a flat set.
double convex_hull_volume(const std::vector<Eigen::Vector3d>& points);

}  // namespace fg

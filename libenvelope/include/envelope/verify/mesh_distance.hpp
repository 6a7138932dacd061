// Exact Euclidean distance from a point or a segment to a triangle mesh (world frame, metres),
// by brute force over the triangles: closest point on a triangle (Voronoi regions), and for a
// segment the least of its crossing (distance 0), its two end points to the triangle, and its
// closest points to the triangle's three edges.
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "geometry/closest_points.hpp"
#include "geometry/triangle_mesh.hpp"

namespace fg {

// Closest points of the segment [p0, p1] (p0 == p1: a point) and the triangle (a, b, c).
double closest_segment_triangle(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                Eigen::Vector3d& on_segment, Eigen::Vector3d& on_triangle);

struct MeshDistance {
  double distance = 0.0;                               // metres
  Eigen::Vector3d on_query = Eigen::Vector3d::Zero();  // closest point of the point/segment
  Eigen::Vector3d on_mesh = Eigen::Vector3d::Zero();   // closest point of the mesh
  std::size_t triangle = 0;                            // the triangle holding on_mesh (lowest index on ties)
};

// The distance from the segment [p0, p1] (p0 == p1: a point) to the mesh, or to the listed
// triangles only (triangles non-null). Throws std::invalid_argument for no triangle.
MeshDistance mesh_distance(const TriangleMesh& mesh, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                           const std::vector<std::size_t>* triangles = nullptr);

}  // namespace fg

#include "envelope/verify/mesh_distance.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace fg {

double closest_segment_triangle(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                Eigen::Vector3d& on_segment, Eigen::Vector3d& on_triangle) {
  const Eigen::Vector3d d = p1 - p0;
  if (d.squaredNorm() > 0) {  // crossing: Moller-Trumbore with t in [0, 1]
    const Eigen::Vector3d e1 = b - a, e2 = c - a, h = d.cross(e2);
    const double det = e1.dot(h);
    if (std::abs(det) > 0) {
      const Eigen::Vector3d s = p0 - a;
      const double u = s.dot(h) / det;
      const Eigen::Vector3d q = s.cross(e1);
      const double v = d.dot(q) / det, t = e2.dot(q) / det;
      if (u >= 0 && v >= 0 && u + v <= 1 && t >= 0 && t <= 1) {
        on_segment = on_triangle = p0 + t * d;
        return 0.0;
      }
    }
  }
  double best = std::numeric_limits<double>::infinity();
  auto take = [&](const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
    const double dist = (x - y).norm();
    if (dist < best) best = dist, on_segment = x, on_triangle = y;
  };
  take(p0, closest_point_on_triangle(p0, a, b, c));
  if (d.squaredNorm() > 0) {
    take(p1, closest_point_on_triangle(p1, a, b, c));
    const Eigen::Vector3d* v[3] = {&a, &b, &c};
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d x, y;
      closest_segment_segment(p0, p1, *v[k], *v[(k + 1) % 3], x, y);
      take(x, y);
    }
  }
  return best;
}

MeshDistance mesh_distance(const TriangleMesh& mesh, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                           const std::vector<std::size_t>* triangles) {
  const std::size_t n = triangles ? triangles->size() : mesh.triangles.size();
  if (n == 0) throw std::invalid_argument("mesh_distance: no triangles");
  MeshDistance best;
  best.distance = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t t = triangles ? (*triangles)[k] : k;
    const auto& tri = mesh.triangles[t];
    Eigen::Vector3d x, y;
    const double d = closest_segment_triangle(p0, p1, mesh.vertices[std::size_t(tri[0])],
                                              mesh.vertices[std::size_t(tri[1])],
                                              mesh.vertices[std::size_t(tri[2])], x, y);
    if (d < best.distance) {
      best.distance = d;
      best.on_query = x;
      best.on_mesh = y;
      best.triangle = t;
    }
  }
  return best;
}

}  // namespace fg

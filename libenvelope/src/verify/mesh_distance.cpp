#include "envelope/verify/mesh_distance.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace fg {

// Ericson, Real-Time Collision Detection, 5.1.5: the Voronoi region of p.
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// Ericson 5.1.9, with degenerate segments handled.
double closest_segment_segment(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                               const Eigen::Vector3d& q0, const Eigen::Vector3d& q1, Eigen::Vector3d& on_p,
                               Eigen::Vector3d& on_q) {
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, t = 0;
  if (a <= 0 && e <= 0) {
  } else if (a <= 0) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 0) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  on_p = p0 + s * d1;
  on_q = q0 + t * d2;
  return (on_p - on_q).norm();
}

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

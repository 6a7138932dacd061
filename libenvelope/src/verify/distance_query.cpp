#include "envelope/verify/distance_query.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "envelope/verify/free_space.hpp"
#include "geometry/clearance.hpp"

namespace fg {
namespace {

constexpr double kProbe = 1e-12;  // metres: the probe's thickness around the query

// A solid holding the segment [p0, p1] and lying within kProbe of it.
SuperEllipsoid probe(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1) {
  SuperEllipsoid s;
  s.exponent = 1.0;
  s.center = 0.5 * (p0 + p1);
  const Eigen::Vector3d d = p1 - p0;
  const double len = d.norm();
  s.semi_axes = Eigen::Vector3d::Constant(kProbe);
  if (len > 0) {
    const Eigen::Vector3d u = d / len;
    const Eigen::Vector3d v = u.unitOrthogonal(), w = u.cross(v);
    s.rotation.col(0) = u;
    s.rotation.col(1) = v;
    s.rotation.col(2) = w;
    s.semi_axes[0] = 0.5 * len + kProbe;
  }
  return s;
}

Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& x, const Eigen::Vector3d& p0,
                                   const Eigen::Vector3d& p1) {
  const Eigen::Vector3d d = p1 - p0;
  const double l2 = d.squaredNorm();
  if (!(l2 > 0)) return p0;
  return p0 + std::clamp((x - p0).dot(d) / l2, 0.0, 1.0) * d;
}

}  // namespace

SuperellipsoidDistance superellipsoid_distance(const SuperEllipsoid& s, const Eigen::Vector3d& p0,
                                               const Eigen::Vector3d& p1) {
  SuperellipsoidDistance r;
  if (s.sigma(p0) <= 0.0 || s.sigma(p1) <= 0.0) {
    r.inside = true;
    r.on_query = r.on_envelope = s.sigma(p0) <= 0.0 ? p0 : p1;
    return r;
  }
  ClearanceOptions co;
  co.tolerance = kProbe;
  co.max_iterations = 500;
  const ClearanceResult c = superellipsoid_clearance(s, probe(p0, p1), co);
  r.converged = c.status != ClearanceResult::Status::max_iterations;
  r.on_envelope = c.point_a;
  r.on_query = closest_on_segment(c.point_b, p0, p1);
  if (c.status == ClearanceResult::Status::intersecting) {
    r.inside = true;
    r.on_query = r.on_envelope;
    return r;
  }
  r.lower_bound = c.lower_bound;
  r.distance = std::max(c.lower_bound, (r.on_query - r.on_envelope).norm());
  return r;
}

DistanceQueryResult query_distances(const TriangleMesh& mesh, const std::vector<SuperEllipsoid>& envelope,
                                    const Eigen::Vector3d& p0, const Eigen::Vector3d& p1) {
  if (mesh.triangles.empty()) throw std::invalid_argument("query_distances: mesh has no triangles");
  if (envelope.empty()) throw std::invalid_argument("query_distances: envelope has no super-ellipsoids");
  if (!p0.allFinite() || !p1.allFinite())
    throw std::invalid_argument("query_distances: non-finite query coordinate");
  DistanceQueryResult r;
  r.mesh = mesh_distance(mesh, p0, p1);
  r.mesh_blade = mesh_components_by_triangle(mesh)[r.mesh.triangle];
  for (std::size_t j = 0; j < envelope.size(); ++j) {
    r.superellipsoids.push_back(superellipsoid_distance(envelope[j], p0, p1));
    r.superellipsoids.back().superellipsoid = j;
    if (r.superellipsoids[j].distance < r.superellipsoids[r.nearest].distance) r.nearest = j;
  }
  return r;
}

}  // namespace fg

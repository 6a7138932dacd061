#include "envelope/core/placement.hpp"

#include <cmath>
#include <limits>

#include "formats/error.hpp"

namespace fg {

SuperEllipsoid place_superellipsoid(const SuperEllipsoid& s, const Placement& p) {
  SuperEllipsoid out = s;
  Eigen::Vector4d c;
  c << s.center, 1.0;
  c.head<3>() *= p.scale;  // the same operations as the mesh loader's placement of a vertex
  out.center = (p.transform * c).head<3>();
  out.rotation = p.transform.topLeftCorner<3, 3>() * s.rotation;
  out.semi_axes = p.scale * s.semi_axes;
  return out;
}

TriangleMesh place_mesh(const TriangleMesh& mesh, const Placement& p) {
  TriangleMesh out = mesh;
  for (Eigen::Vector3d& v : out.vertices) {
    Eigen::Vector4d x;
    x << v, 1.0;
    x.head<3>() *= p.scale;
    v = (p.transform * x).head<3>();
  }
  return out;
}

Placement compose_placements(const Placement& a, const Placement& b) {
  Placement c;
  c.scale = b.scale * a.scale;
  const Eigen::Matrix3d rb = b.transform.topLeftCorner<3, 3>();
  c.transform.topLeftCorner<3, 3>() = rb * a.transform.topLeftCorner<3, 3>();
  c.transform.topRightCorner<3, 1>() =
      b.scale * (rb * a.transform.topRightCorner<3, 1>()) + b.transform.topRightCorner<3, 1>();
  return c;
}

EnvelopeFile place_envelope(const EnvelopeFile& env, const Placement& p, const std::string& name) {
  validate_placement(p, name);
  EnvelopeFile out = env;
  out.total_volume = 0.0;
  for (EnvelopeRecord& r : out.superellipsoids) {
    const SuperEllipsoid s = place_superellipsoid(superellipsoid_from_record(r), p);
    r.center = s.center;
    r.rotation = s.rotation;
    r.semi_axes = s.semi_axes;
    r.volume = s.volume();
    out.total_volume += r.volume;
  }
  MeshSource src;
  src.mesh = "(unknown)";
  if (const std::optional<MeshSource> old = read_source_json(env.extra, name)) src = *old;
  src.placement = compose_placements(src.placement, p);
  out.extra["source"] = source_json(src);
  return out;
}

CoordinatePrecision coordinate_precision(const TriangleMesh& file_mesh, double scale) {
  CoordinatePrecision c;
  c.float32 = true;
  for (const Eigen::Vector3d& v : file_mesh.vertices) {
    c.max_norm = std::max(c.max_norm, v.norm());
    for (int i = 0; i < 3; ++i)
      if (double(float(v[i])) != v[i]) c.float32 = false;
  }
  c.unit_roundoff = c.float32 ? std::ldexp(1.0, -24) : std::ldexp(1.0, -53);
  const double tiny = c.float32 ? std::ldexp(1.0, -149) : std::numeric_limits<double>::denorm_min();
  // (1 + 4u): max_norm is itself rounded, and the meant |v| may exceed the stored one by u |v|
  c.bound = scale * (c.unit_roundoff * c.max_norm * (1.0 + 4.0 * c.unit_roundoff) + std::sqrt(3.0) * tiny);
  return c;
}

}  // namespace fg

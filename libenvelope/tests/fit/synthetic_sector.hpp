// A synthetic "sector" for the clustering tests: thin flat super-ellipsoid plates side by side,
// each a tessellated closed mesh, in one triangle list over shared vertices.
#pragma once
#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "geometry/tessellate.hpp"

namespace fg::test {

using V = Eigen::Vector3d;

// A "sector": thin curved-ish plates (flat super-ellipsoids) side by side, `gap` apart, as one
// triangle soup over shared vertices.
struct Sector {
  std::vector<V> points, normals;
  std::vector<std::array<int, 3>> faces;
  std::vector<int> plate;  // plate of every vertex (the truth)
};
inline Sector make_sector(int plates, double gap, int level = 3) {
  Sector s;
  for (int p = 0; p < plates; ++p) {
    fg::SuperEllipsoid se;
    se.center = V(0.5, p * gap, 0.3);
    se.rotation = Eigen::AngleAxisd(0.3 * p, V::UnitZ()).toRotationMatrix();
    se.semi_axes = V(0.05, 0.003, 0.04 + 0.01 * p);
    se.exponent = 2.0;
    const fg::TriangleMesh m = fg::tessellate(se, level);
    const int base = static_cast<int>(s.points.size());
    std::vector<V> nsum(m.num_vertices(), V::Zero());
    for (std::size_t t = 0; t < m.num_triangles(); ++t) {
      const auto& tri = m.triangles[t];
      s.faces.push_back({base + tri[0], base + tri[1], base + tri[2]});
      for (int j = 0; j < 3; ++j) nsum[tri[j]] += m.area(t) * m.normal(t);
    }
    for (std::size_t v = 0; v < m.num_vertices(); ++v) {
      s.points.push_back(m.vertices[v]);
      s.normals.push_back(nsum[v].normalized());
      s.plate.push_back(p);
    }
  }
  return s;
}

}  // namespace fg::test

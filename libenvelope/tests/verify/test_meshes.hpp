// Small meshes made by code for the verification tests.
#pragma once
#include <map>
#include <tuple>

#include "envelope/core/mesh.hpp"

namespace fgtest {

// Axis-aligned box [lo, hi] with an m x m grid on each face, outward counter-clockwise winding,
// shared vertices (closed).
inline void append_box(fg::TriangleMesh& mesh, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int m) {
  std::map<std::tuple<int, int, int>, int> index;
  auto vertex = [&](int i, int j, int k) {
    auto [it, fresh] = index.emplace(std::make_tuple(i, j, k), int(mesh.vertices.size()));
    if (fresh) {
      const Eigen::Vector3d f(double(i) / m, double(j) / m, double(k) / m);
      mesh.vertices.push_back(lo + (hi - lo).cwiseProduct(f));
    }
    return it->second;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (int a = 0; a < m; ++a)
        for (int b = 0; b < m; ++b) {
          int c[4][3];
          const int du[4] = {0, 1, 1, 0}, dv[4] = {0, 0, 1, 1};
          for (int q = 0; q < 4; ++q) {
            c[q][axis] = side * m;
            c[q][u] = a + du[q];
            c[q][v] = b + dv[q];
          }
          int id[4];
          for (int q = 0; q < 4; ++q) id[q] = vertex(c[q][0], c[q][1], c[q][2]);
          // (u, v, axis) is right-handed: counter-clockwise in (u, v) faces +axis.
          if (side == 1) {
            mesh.triangles.emplace_back(id[0], id[1], id[2]);
            mesh.triangles.emplace_back(id[0], id[2], id[3]);
          } else {
            mesh.triangles.emplace_back(id[0], id[2], id[1]);
            mesh.triangles.emplace_back(id[0], id[3], id[2]);
          }
        }
    }
}

inline fg::TriangleMesh box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int m) {
  fg::TriangleMesh mesh;
  append_box(mesh, lo, hi, m);
  return mesh;
}

}  // namespace fgtest

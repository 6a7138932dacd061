// Test data made by code: a closed thin twisted box (a blade-like shell) sampled on a
// barycentric grid per triangle, with its exact cover radius (every mesh point is within r of a
// sample of its own triangle: sub-triangles are right triangles, r = hypotenuse / 2).
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <vector>

namespace fgtest {
using V = Eigen::Vector3d;

struct Shell {
  std::vector<std::array<V, 3>> triangles;
  std::vector<V> points, normals;
  double cover_radius = 0;
};

inline V twist(const V& p) {  // a gentle twist about x and a camber: normals stay per face
  const double a = 8.0 * p.x();
  return V(p.x(), std::cos(a) * p.y() - std::sin(a) * p.z(), std::sin(a) * p.y() + std::cos(a) * p.z() + 3 * p.x() * p.x());
}

inline Shell make_shell(int segments = 8, int m = 6) {
  Shell s;
  const double L = 0.06, W = 0.02, T = 0.003;
  // Box subdivided along x so that the twist bends it; faces: +-y, +-z, ends.
  for (int k = 0; k < segments; ++k) {
    const double x0 = -L / 2 + L * k / segments, x1 = -L / 2 + L * (k + 1) / segments;
    const V c[8] = {V(x0, -W / 2, -T / 2), V(x1, -W / 2, -T / 2), V(x1, W / 2, -T / 2), V(x0, W / 2, -T / 2),
                    V(x0, -W / 2, T / 2),  V(x1, -W / 2, T / 2),  V(x1, W / 2, T / 2),  V(x0, W / 2, T / 2)};
    auto quad = [&](int a, int b, int cc, int d) {
      s.triangles.push_back({twist(c[a]), twist(c[b]), twist(c[cc])});
      s.triangles.push_back({twist(c[a]), twist(c[cc]), twist(c[d])});
    };
    quad(4, 5, 6, 7);  // top (+z)
    quad(3, 2, 1, 0);  // bottom
    quad(0, 1, 5, 4);  // -y
    quad(2, 3, 7, 6);  // +y
    if (k == 0) quad(0, 4, 7, 3);
    if (k == segments - 1) quad(1, 2, 6, 5);
  }
  for (const auto& t : s.triangles) {
    const V n = (t[1] - t[0]).cross(t[2] - t[0]).normalized();
    for (int i = 0; i <= m; ++i)
      for (int j = 0; i + j <= m; ++j) {
        const double u = double(i) / m, v = double(j) / m;
        s.points.push_back(t[0] + u * (t[1] - t[0]) + v * (t[2] - t[0]));
        s.normals.push_back(n);
      }
    // Sub-triangles are similar to t scaled by 1/m; a point of a triangle is within its
    // circumradius of a vertex. Circumradius R = abc / (4 area).
    const double a = (t[1] - t[0]).norm(), b = (t[2] - t[1]).norm(), c = (t[0] - t[2]).norm();
    const double area = 0.5 * (t[1] - t[0]).cross(t[2] - t[0]).norm();
    s.cover_radius = std::max(s.cover_radius, a * b * c / (4 * area) / m * (1 + 1e-9));
  }
  return s;
}
}  // namespace fgtest

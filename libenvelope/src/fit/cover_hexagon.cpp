#include "envelope/fit/cover_hexagon.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace fg {

std::array<Eigen::Vector3d, 6> cover_hexagon(const Eigen::Vector3d& p, const Eigen::Vector3d& n, double r) {
  const Eigen::Vector3d a = n.cwiseAbs();
  const Eigen::Vector3d e = (a.x() <= a.y() && a.x() <= a.z()) ? Eigen::Vector3d::UnitX()
                            : (a.y() <= a.z())                 ? Eigen::Vector3d::UnitY()
                                                               : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d t1 = n.cross(e).normalized();
  const Eigen::Vector3d t2 = n.normalized().cross(t1);
  // Slightly above r / cos 30deg so that rounding of the corners cannot cut into the disc.
  const double R = r / std::cos(M_PI / 6.0) * (1.0 + 1e-12);
  std::array<Eigen::Vector3d, 6> out;
  for (int k = 0; k < 6; ++k) {
    const double th = k * M_PI / 3.0;
    out[k] = p + R * (std::cos(th) * t1 + std::sin(th) * t2);
  }
  return out;
}

}  // namespace fg

// Test scenes shared by the guidance tests: a thin vertical plate.
#pragma once
#include <Eigen/Core>

#include "geometry/superellipsoid.hpp"

namespace fg_test {

// A thin plate centred at c with normal y, long axis x (half-width w), height z (half-height
// hgt), half-thickness t.
inline fg::SuperEllipsoid plate(const Eigen::Vector3d& c, double w, double hgt, double t = 0.002) {
  fg::SuperEllipsoid se;
  se.center = c;
  se.semi_axes = Eigen::Vector3d(w, hgt, t);
  se.rotation.col(0) = Eigen::Vector3d::UnitX();
  se.rotation.col(1) = Eigen::Vector3d::UnitZ();
  se.rotation.col(2) = -Eigen::Vector3d::UnitY();
  se.exponent = 3.0;
  return se;
}

}  // namespace fg_test

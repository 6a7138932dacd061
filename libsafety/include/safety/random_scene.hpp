// Seeded random scenes for property tests and benchmarks: 1..max_superellipsoids random
// super-ellipsoids (exponent n uniform in [1, 3], semi-axes in [0.01, 0.05] m with the shortest
// in [0.003, 0.01] m, uniform random rotation) around `center`, and a straight reference through
// one of them (roughly along its shortest axis with probability 1/2, else in a random
// direction) from a start point outside every super-ellipsoid and its judgment set, at a
// constant speed in [0.05, 0.3] m/s, sampled at 100 Hz. Same seed, same scene.
#pragma once
#include <cstdint>
#include <vector>

#include "geometry/superellipsoid.hpp"
#include "formats/trajectory_csv.hpp"

namespace fg {

struct RandomSceneOptions {
  int max_superellipsoids = 3;
  Eigen::Vector3d center = Eigen::Vector3d(0.5, 0.0, 0.3);  // m, base frame (Franka workspace)
  double spread = 0.06;   // m, centers within +-spread of `center`
  double length = 0.3;    // m, reference length
};

struct RandomScene {
  std::vector<SuperEllipsoid> envelope;
  Reference reference;
};

RandomScene random_scene(std::uint64_t seed, const RandomSceneOptions& opt = {});

}  // namespace fg

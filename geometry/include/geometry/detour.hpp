// The detour of a trajectory from its reference (paper Fig. 7(c)): the largest distance between
// the position and the reference at the same sample, max_i |p_i - r_i|. One definition for the
// filter's metrics (libsafety/src/metrics.cpp) and the pictures (libplot's plot_trajectories).
#pragma once
#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <vector>

namespace fg {

inline double tracking_error(const Eigen::Vector3d& p, const Eigen::Vector3d& r) { return (p - r).norm(); }

struct Detour {
  double length = 0.0;    // m (0 for no samples)
  std::size_t index = 0;  // the first sample where it is attained
};

// Over the first min(p.size(), r.size()) samples.
inline Detour detour(const std::vector<Eigen::Vector3d>& p, const std::vector<Eigen::Vector3d>& r) {
  Detour d;
  for (std::size_t i = 0; i < std::min(p.size(), r.size()); ++i) {
    const double e = tracking_error(p[i], r[i]);
    if (e > d.length) {
      d.length = e;
      d.index = i;
    }
  }
  return d;
}

}  // namespace fg

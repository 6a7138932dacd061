#include "envelope/verify/union_volume.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "envelope/verify/embree_scene.hpp"

namespace fg {

UnionVolumeResult union_volume(const std::vector<SuperEllipsoid>& envelope, const UnionVolumeOptions& opt) {
  if (envelope.empty()) throw std::invalid_argument("union_volume: empty envelope");
  if (opt.resolution < 8) throw std::invalid_argument("union_volume: resolution must be >= 8");
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (const auto& s : envelope) {
    Eigen::Vector3d a, b;
    s.aabb(a, b);
    lo = lo.cwiseMin(a);
    hi = hi.cwiseMax(b);
  }
  const Eigen::Vector3d ext = hi - lo;
  const double h = ext.maxCoeff() / opt.resolution;
  const RayScene scene(nullptr, &envelope);
  UnionVolumeResult res;
  res.cell_size = h;
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    const int nu = std::max(1, int(std::ceil(ext[u] / h))), nv = std::max(1, int(std::ceil(ext[v] / h)));
    // Centre the grid on the box so that no side is favoured.
    const double u0 = lo[u] + 0.5 * (ext[u] - nu * h), v0 = lo[v] + 0.5 * (ext[v] - nv * h);
    std::vector<double> chord(std::size_t(nu) * std::size_t(nv), 0.0);
    const double pad = 1e-3 * ext[axis] + 1e-9;
    tbb::parallel_for(0, nv, [&](int j) {
      std::vector<SceneInterval> iv;
      for (int i = 0; i < nu; ++i) {
        Eigen::Vector3d o;
        o[axis] = lo[axis] - pad;
        o[u] = u0 + (i + 0.5) * h;
        o[v] = v0 + (j + 0.5) * h;
        const Eigen::Vector3d d = Eigen::Vector3d::Unit(axis);
        scene.envelope_intervals(o, d, 0.0, ext[axis] + 2 * pad, iv);
        chord[std::size_t(j) * std::size_t(nu) + std::size_t(i)] = union_length(iv, 0.0, ext[axis] + 2 * pad);
      }
    });
    // Serial, ordered sums: deterministic.
    double sum = 0.0, boundary = 0.0;
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        const double c = chord[std::size_t(j) * std::size_t(nu) + std::size_t(i)];
        sum += c;
        double m = c;
        bool differs = false;
        const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
        for (int k = 0; k < 4; ++k) {
          const int a = i + di[k], b = j + dj[k];
          const double cn = (a < 0 || b < 0 || a >= nu || b >= nv) ? 0.0
                                                                     : chord[std::size_t(b) * std::size_t(nu) + std::size_t(a)];
          if ((cn > 0) != (c > 0)) differs = true;
          m = std::max(m, cn);
        }
        if (differs) boundary += m;
      }
    res.estimates[std::size_t(axis)] = sum * h * h;
    res.boundary_bound = std::max(res.boundary_bound, boundary * h * h);
    res.rays += std::size_t(nu) * std::size_t(nv);
  }
  const auto [mn, mx] = std::minmax_element(res.estimates.begin(), res.estimates.end());
  res.volume = (res.estimates[0] + res.estimates[1] + res.estimates[2]) / 3.0;
  res.spread = *mx - *mn;
  res.error_bound = res.spread + 0.5 * res.boundary_bound;
  return res;
}

}  // namespace fg

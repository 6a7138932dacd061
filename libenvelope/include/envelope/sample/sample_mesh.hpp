// Sampling a triangle mesh into a point cloud with normals: the input of clustering (the
// paper's eqs. 5-6 need a position p_i and a normal n_i per point).
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>

#include "envelope/core/mesh.hpp"
#include "formats/ply.hpp"

namespace fg {

enum class SampleMode {
  cover,       // default: barycentric grid on every triangle, with a proven cover radius
  uniform,     // exactly `points` area-weighted uniform random points
  blue_noise,  // Poisson-disk dart throwing, no two points closer than `spacing`
};

// Blue-noise candidates at most (darts_per_area * area / spacing^2); a smaller spacing is refused
// before sampling (docs/robustness.md has the points and time at the limit).
inline constexpr double kMaxBlueNoiseDarts = 1e7;

struct SampleOptions {
  SampleMode mode = SampleMode::cover;
  std::size_t points = 0;      // uniform: number of points, > 0
  double spacing = 0.0;        // blue_noise: minimum distance between points, metres, > 0
  double cover_spacing = 0.0;  // cover: target sub-triangle edge h, metres; 0 = sqrt(area/20000)
  bool smooth_normals = false; // uniform/blue_noise: area-weighted vertex normals interpolated
  bool orient = true;          // run orient_outward on a copy first (closed components only)
  std::uint64_t seed = 1;      // uniform/blue_noise: every random choice derives from it
  // blue_noise: candidates thrown = darts_per_area * area / spacing^2 (saturation ~0.7/spacing^2)
  double darts_per_area = 30.0;
  std::function<void(double)> progress;  // optional, called with the fraction done
};

struct SampleResult {
  PointCloud cloud;            // points on the mesh, unit normals, provenance comments
  double cover_radius = 0.0;   // cover: every mesh point is within this of a sample carrying
                               // its own triangle's normal (0 for the random modes)
  double cover_spacing = 0.0;  // cover: the h used
  std::size_t triangles_flipped = 0;  // by orient_outward
  MeshTopology topology;       // of the input mesh (before orientation)
};

// Samples `mesh` (world frame, metres). Cover mode (eq.-free, the safety argument of the
// envelope): triangle T is cut into m_T^2 similar sub-triangles, m_T = ceil(longest edge / h);
// all sub-triangle corners are emitted with T's face normal; a sample is dropped only when an
// earlier one has a bit-identical position AND normal. The cover radius is
//   r = max_T R_T / m_T,   R_T = circumradius (acute or right T) or half the longest edge,
// i.e. the smallest-enclosing-circle radius of a sub-triangle, which bounds the distance from
// any point of it to its nearest corner; r is rounded up by a few ulps for the positions'
// rounding. Random modes use std::mt19937_64 with a fixed double conversion and chunked
// streams (seed, chunk) so results do not depend on the thread count.
// Comments written: "fghocbf sampler <mode> seed <s>" (+ "fghocbf sampler cover spacing <h>",
// "fghocbf cover_radius <r>" in cover mode). Throws std::invalid_argument for bad options.
SampleResult sample_mesh(const TriangleMesh& mesh, const SampleOptions& opt = {});

// Smallest-enclosing-circle radius of a triangle (circumradius if no angle is obtuse, else half
// the longest edge): every point of the triangle is within it of one of the corners.
double triangle_cover_radius(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                             const Eigen::Vector3d& c);

}  // namespace fg

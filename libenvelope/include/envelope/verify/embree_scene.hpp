// One ray-query scene over a blade mesh and an envelope, built on Embree 3 (the only place the
// project uses it; this header does not include Embree). World frame, metres.
// The blade triangles are Embree triangle geometry. Each super-ellipsoid is Embree user
// geometry (bounds from SuperEllipsoid::aabb, intersection by the exact double-precision
// intersect_ray_superellipsoid), or, for comparison (envelope_as_triangles), its tessellation.
// Embree traverses in float; every reported t is recomputed in double from the double inputs
// (the exact interval for a super-ellipsoid, Moller-Trumbore for a triangle), so results do not
// depend on traversal order or float rounding beyond the float box culling (boxes are padded).
// Queries are const and thread-safe.
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <memory>
#include <vector>

#include "envelope/core/mesh.hpp"
#include "geometry/superellipsoid.hpp"

namespace fg {

struct RaySceneOptions {
  bool envelope_as_triangles = false;  // true: super-ellipsoids as tessellated triangles
  int tessellation_level = 3;          // for envelope_as_triangles (1280 triangles each)
};

struct SceneHit {
  enum class Kind { none, mesh, envelope };
  Kind kind = Kind::none;
  double t = std::numeric_limits<double>::infinity();  // in units of |direction|
  std::size_t primitive = 0;  // mesh triangle index, or super-ellipsoid index
};

struct SceneInterval {
  double t_enter = 0.0, t_exit = 0.0;  // clipped to the query's [t_near, t_far]
  std::size_t superellipsoid = 0;
};

class RayScene {
 public:
  enum class Target { all, mesh, envelope };
  // mesh and envelope may be null (empty); both must outlive the scene. Throws
  // std::runtime_error if Embree fails.
  RayScene(const TriangleMesh* mesh, const std::vector<SuperEllipsoid>* envelope,
           const RaySceneOptions& opt = {});
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  // Closest hit with t in [t_near, t_far] along origin + t * direction. A ray starting inside
  // a super-ellipsoid hits it where it leaves (t_exit).
  SceneHit first_hit(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_near,
                     double t_far, Target target = Target::all) const;

  // Every super-ellipsoid's inside interval meeting [t_near, t_far], clipped to it, sorted by
  // (t_enter, index). Exact mode only (throws std::logic_error with envelope_as_triangles).
  void envelope_intervals(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_near,
                          double t_far, std::vector<SceneInterval>& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Length of the union of intervals (any order) inside [t_near, t_far].
double union_length(std::vector<SceneInterval> intervals, double t_near, double t_far);

}  // namespace fg

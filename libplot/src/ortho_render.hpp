// Internal: an orthographic ray-cast of capsules (opaque, shaded) under a see-through envelope,
// into one panel of a figure (plot_arm). Not public.
#pragma once
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "geometry/superellipsoid.hpp"
#include "geometry/triangle_mesh.hpp"
#include "plot/arm_pose.hpp"
#include "plot/plot_image.hpp"

namespace fg::plot {

struct ShadedCapsule {
  Capsule capsule;
  Color color;
};

// Distance t >= 0 along the unit ray o + t d to the capsule's surface (the nearest entry), or a
// negative value for a miss; o inside gives 0.
double ray_capsule(const Capsule& c, const Eigen::Vector3d& o, const Eigen::Vector3d& d);

// Every pixel of panel p (its view rows orthonormal; the viewer looks along -(u x v)) gets the
// nearest capsule, shaded c (0.35 + 0.65 |n . view|), or stays as it is; each super-ellipsoid
// entered in front of it blends in (1 - alpha) under + alpha * shaded envelope_color, the
// farthest first. A mesh, when given, is opaque like the capsules (grey, shaded the same way; Embree
// rays). Deterministic, one thread.
void render_ortho(cv::Mat& img, const PanelMap& p, const std::vector<SuperEllipsoid>& envelope,
                  const std::vector<ShadedCapsule>& capsules, Color envelope_color, double alpha,
                  const TriangleMesh* mesh = nullptr);

inline constexpr Color kOrthoMeshColor{190, 190, 182};

}  // namespace fg::plot

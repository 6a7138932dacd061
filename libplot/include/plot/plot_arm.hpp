// fg-plot arm: the whole arm (its body capsules as the filter guards them) at a few instants of
// a safe trajectory, with the envelope, so one sees every body part clear the blades.
//   One column per instant; rows "oblique" (the whole arm, orthographic, from azimuth/elevation
//   as in Fig. 7's 3-D panel), then close-ups on the envelope and the tip path (the arm clipped
//   at their edges): "close" (the same oblique view), "top" (XY, looking down -z) and "front"
//   (XZ, looking along +y). Each panel is ray-cast: the capsules
//   opaque and shaded (the tool in tool_color, links in link_color), the envelope's
//   super-ellipsoids see-through on top of whatever lies behind them (envelope_alpha), the
//   whole tip path as a thin light line, the part already travelled dark, the tip a disc.
//   Under each column: t and, when the trajectory carries them, the smallest body sigma of
//   that row (h_body_min) and the body it belongs to. All panels of a row share one scale.
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "geometry/superellipsoid.hpp"
#include "geometry/triangle_mesh.hpp"
#include "plot/arm_pose.hpp"
#include "plot/plot_image.hpp"

namespace fg {

struct PlotArmOptions {
  int frame_width = 330, frame_height = 260;  // pixels per panel, >= 120 x 100
  double azimuth_deg = -60.0, elevation_deg = 30.0;
  double envelope_alpha = 0.45;               // in [0, 1]
  Color tool_color{235, 120, 20};             // the capsule named "tool" (the endoscope)
  Color link_color{110, 125, 150};            // every other capsule
  Color envelope_color{120, 160, 215};
  std::string title = "The arm along the safe trajectory: links 1-7 and the endoscope as capsules";
};

// poses: 1..12, each with at least one capsule; path: the tip path (>= 1 point), pose.row
// indexes it. Panels "oblique0".."obliqueN-1", then "close0".., "top0".., "front0".. (PanelMap maps world points to pixels).
// Throws std::invalid_argument on bad shapes or options.
// mesh: drawn opaque and grey in every panel when given (the blades, so the passage shows).
Figure plot_arm(const std::vector<SuperEllipsoid>& envelope, const std::vector<Eigen::Vector3d>& path,
                const std::vector<ArmPose>& poses, const PlotArmOptions& opt = {}, const TriangleMesh* mesh = nullptr);

// The azimuth and elevation (degrees, PlotArmOptions' convention) of the view from eye towards
// look_at (m, base frame; an orthographic view keeps only the direction). Throws
// std::invalid_argument when they coincide or are not finite.
void view_from_eye(const Eigen::Vector3d& eye, const Eigen::Vector3d& look_at, double& azimuth_deg,
                   double& elevation_deg);

}  // namespace fg

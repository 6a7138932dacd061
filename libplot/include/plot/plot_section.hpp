// fg-plot section: the cross-section of the blade mesh, the envelope and the endoscope shaft in
// a plane through the tool tip, so that the gap between the shaft and a blade is seen and measured.
//   The plane's 2D coordinates: (u, v) = ((p - tip) . u_axis, (p - tip) . v_axis), metres, with
//   u_axis x v_axis = -normal (the picture is seen looking along the normal, as the endoscope
//   sees when the normal is the tool axis). Drawn over [-half_width, half_width]^2: each
//   super-ellipsoid's section filled light in its cluster colour with its boundary (sigma = 0 on
//   the pixel grid) darker, the shaft's section (every plane point within the shaft radius of
//   its axis) orange, the mesh's section (triangle-plane intersection segments) as lines of
//   kMeshSectionColor, the tip as a disc, and the smallest distances from the shaft to the mesh
//   section and to the envelope section as dashed lines with their lengths in mm.
#pragma once
#include <Eigen/Core>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "formats/trajectory_csv.hpp"
#include "geometry/superellipsoid.hpp"
#include "geometry/triangle_mesh.hpp"
#include "plot/arm_pose.hpp"
#include "plot/plot_image.hpp"

namespace fg {

inline constexpr Color kMeshSectionColor{120, 60, 20};
inline constexpr Color kShaftColor{235, 120, 20};

struct SectionPlane {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();   // m, base frame (the tip)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit
  Eigen::Vector3d u_axis = Eigen::Vector3d::UnitX(), v_axis = Eigen::Vector3d::UnitY();  // unit, in the plane
  Eigen::Vector2d to_plane(const Eigen::Vector3d& p) const {
    return {(p - origin).dot(u_axis), (p - origin).dot(v_axis)};
  }
};

// The plane through origin with this normal (any length > 0): u_axis is the world axis least
// aligned with the normal (x before y before z on ties) made orthogonal to it, v_axis = u_axis x
// normal. Throws std::invalid_argument for a zero or non-finite normal.
SectionPlane section_plane(const Eigen::Vector3d& origin, const Eigen::Vector3d& normal);

// The tip, the shaft and its axis at the row of a safe trajectory nearest time t (s).
struct SectionPose {
  double t = 0;         // s, the row's own t
  std::size_t row = 0;  // 0-based
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit, flange to tip
  Capsule shaft;                                    // the endoscope (the kinematics' "tool" capsule)
  bool from_q = false;  // false: no q columns, the axis is the velocity and the shaft assumed along it
};
// With q1..qN and a kinematics: arm_poses at that row (the tip check included), the capsule named
// "tool" and the tool's z axis. Without q: the axis along the velocity (vx,vy,vz, else a central
// difference of x,y,z), the shaft tool_length back from the tip with tool_radius. Throws
// InputError "<file>: ..." for missing columns, t outside the rows' span by more than one step,
// a standing tip without q (no velocity) and no fallback_axis (zero: none), or a kinematics
// without a "tool" capsule.
SectionPose section_pose(const Table& safe, double t, const ArmKinematics& kinematics,
                         const std::string& file, double tool_length, double tool_radius,
                         const Eigen::Vector3d& fallback_axis = Eigen::Vector3d::Zero());

// The mesh's section: one segment (3D, in the plane) per triangle the plane crosses.
std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> mesh_section(const TriangleMesh& mesh,
                                                                      const SectionPlane& plane);

struct PlotSectionOptions {
  double half_width = 0.03;  // m, > 0: the square shown around the tip
  int size = 800;            // pixels of the square panel, 200..4096
  std::string title = "Cross-section at the tool tip: mesh, envelope and endoscope shaft";
  std::string subtitle;  // e.g. the time and how the normal was chosen
};

struct SectionFigure : Figure {
  std::size_t mesh_segments = 0;                                        // segments inside the panel
  double shaft_to_mesh = std::numeric_limits<double>::quiet_NaN();      // m: exact (segment to shaft
                                                                        //   capsule), < 0 overlapping
  double shaft_to_envelope = std::numeric_limits<double>::quiet_NaN();  // m: to the boundary pixels'
                                                                        //   centres (to the pixel); NaN: none
};

// Panel "section": u, v as above (PanelMap view rows = u_axis, v_axis, ranges about the tip's
// (u, v)). Throws InputError "the plane ... misses the mesh" when no triangle crosses it, or
// "... none of it within --half-width" when no segment reaches the square; std::invalid_argument
// for bad options.
SectionFigure plot_section(const TriangleMesh& mesh, const std::vector<SuperEllipsoid>& envelope,
                           const SectionPlane& plane, const Capsule& shaft,
                           const PlotSectionOptions& opt = {});

}  // namespace fg

// Parametric blade scenes for tests and examples: one NACA 4-digit blade or a cascade of them
// (the paper's simulation scene: three small-curvature surfaces 0.2 m and 0.1 m apart).
#pragma once
#include <Eigen/Core>
#include <vector>

#include "envelope/core/mesh.hpp"

namespace fg {

// 3,000,000: writing 4,000,000 (through assimp's STL exporter) peaked at 1.14 GB
// (scripts/memory_bounds.py); 3,000,000 stay under 0.9 GB.
inline constexpr std::size_t kMaxSceneTriangles = 3'000'000;
inline constexpr double kMaxSceneSize = 1e3;                     // metres

struct BladeOptions {
  double chord = 0.1;        // metres, at the hub
  double chord_tip = 0.0;    // metres at the tip; 0 = same as chord (no taper)
  double span = 0.2;         // metres, hub to tip
  double camber = 0.02;      // NACA m: maximum camber, fraction of chord (first digit / 100)
  double camber_pos = 0.4;   // NACA p: chordwise position of max camber (second digit / 10)
  double thickness = 0.10;   // NACA t: maximum thickness, fraction of chord (last two / 100)
  double twist_hub = 0.0;    // radians, section rotation about the span axis at the hub
  double twist_tip = 0.0;    // radians, at the tip (linear in between)
  double lean = 0.0;         // radians, tilt of the stacking line towards +y (pitch direction)
  double sweep = 0.0;        // radians, tilt of the stacking line towards +x (chord direction)
  double stack = 0.5;        // chordwise fraction of the stacking (twist) axis
  int chord_points = 48;     // intervals per side (cosine spaced), >= 4
  int span_stations = 24;    // intervals along the span, >= 1
};

struct BladeSceneOptions {
  BladeOptions blade;
  int count = 1;               // blades in the cascade, >= 1
  double pitch = 0.1;          // metres between consecutive stacking axes, along +y
  std::vector<double> gaps;    // optional: count-1 individual pitches (overrides pitch)
  Eigen::Vector3d position{0.5, 0.0, 0.2};   // hub stacking point of blade 0, base frame
  Eigen::Vector3d rpy{0.0, 0.0, 0.0};        // roll, pitch, yaw (radians, Rz*Ry*Rx) of the scene
};

// Blade frame before placement: chord along +x (leading edge at x = -stack*chord), thickness
// and camber along +y, span along +z from 0 to span. The NACA 4-digit section (closed trailing
// edge: thickness coefficient -0.1036) is lofted through span_stations+1 sections and closed by
// hub and tip caps, so each blade is one closed, consistently and outward oriented shell;
// blades of a cascade are disjoint shells. Placement: p_world = position + R(rpy) p_scene.
// Throws std::invalid_argument for more than kMaxSceneTriangles triangles (estimated from the
// options before building), lengths, pitches or positions beyond kMaxSceneSize, non-positive sizes, thickness outside (0, 0.4], camber
// outside [0, 0.1), blades that would overlap (gap not larger than the section's extent).
TriangleMesh make_blade_scene(const BladeSceneOptions& opt = {});

// The section polygon (2 * chord_points vertices, counter-clockwise, no repeat) of a chord-1
// NACA section in its own frame: x from 0 (leading edge) to 1, camber along +y.
std::vector<Eigen::Vector2d> naca4_section(double camber, double camber_pos, double thickness,
                                           int chord_points);

}  // namespace fg

// The endoscope's view: a pinhole camera at the tool tip rendering the blade (Embree ray casting,
// headlight shading) with the envelope's super-ellipsoids overlaid semi-transparently.
//   Frame: world (Franka base), metres. Image: row 0 at the top, B, G, R bytes, row-major.
//   Pixel (c, r) looks along forward + ((c + 0.5) - W/2) / f * right - ((r + 0.5) - H/2) / f * up,
//   f = (W/2) / tan(fov/2), right = forward x up (normalised, up re-orthogonalised).
//   Blade pixel: grey g = 40 + 190 |n . d| (n face normal, d unit ray), as B, G, R = g, g, g.
//   Background: kViewBackground. Envelope: where a ray enters super-ellipsoid i (sigma = 0, eq. 15)
//   before it hits the blade, the pixel becomes (1 - alpha) * under + alpha * colour_i, with
//   colour_i = cluster palette of the plots (plot_image.hpp cluster_color), nearest entry only.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "geometry/triangle_mesh.hpp"
#include "geometry/superellipsoid.hpp"

namespace fg {

struct ViewCamera {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // metres, base frame
  Eigen::Vector3d forward = Eigen::Vector3d::UnitX();  // viewing direction (any length > 0)
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();       // not parallel to forward
};

// The camera at a tool-tip sample: looking along the velocity v (if |v| > 0, else `fallback`),
// up = world z unless v is nearly vertical, then world x.
ViewCamera tip_camera(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                      const Eigen::Vector3d& fallback = Eigen::Vector3d::UnitX());

struct RenderViewOptions {
  int width = 320, height = 240;          // pixels, >= 8
  double fov_deg = 70.0;                  // horizontal field of view, (0, 170)
  double envelope_alpha = 0.35;           // overlay opacity in [0, 1]
  std::vector<std::uint8_t> palette_rgb;  // 3 bytes per super-ellipsoid colour; empty: built-in palette
};

struct RenderedView {
  int width = 0, height = 0;
  std::vector<std::uint8_t> bgr;
  std::size_t blade_pixels = 0;     // pixels whose ray hit the blade
  std::size_t envelope_pixels = 0;  // pixels tinted by a super-ellipsoid
};

inline constexpr std::uint8_t kViewBackground[3] = {28, 24, 20};  // B, G, R: dark

// Throws std::invalid_argument for bad options or a degenerate camera. Deterministic (Embree in
// one thread; each pixel is independent).
RenderedView render_view(const TriangleMesh& mesh, const std::vector<SuperEllipsoid>& envelope,
                         const ViewCamera& camera, const RenderViewOptions& opt = {});

// Distance t >= 0 along the unit ray o + t d where it first enters the solid sigma <= 0, or a
// negative value for a miss; 0 if o is inside. geometry's exact intersect_ray_superellipsoid.
double ray_enter_superellipsoid(const SuperEllipsoid& se, const Eigen::Vector3d& o, const Eigen::Vector3d& d);

}  // namespace fg

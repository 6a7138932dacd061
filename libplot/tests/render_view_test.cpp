#include "plot/render_view.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

namespace fg {
namespace {

TriangleMesh wall(double x, double half) {  // a square at distance x facing -x
  TriangleMesh m;
  m.vertices = {{x, -half, -half}, {x, half, -half}, {x, half, half}, {x, -half, half}};
  m.triangles = {{0, 2, 1}, {0, 3, 2}};
  return m;
}

// The ray through pixel (c, r) exactly as the header's contract states it.
Eigen::Vector3d ray(const RenderViewOptions& o, int c, int r) {  // camera at 0, forward +x, up +z
  const double f = 0.5 * o.width / std::tan(0.5 * o.fov_deg * M_PI / 180.0);
  const Eigen::Vector3d fwd(1, 0, 0), right(0, -1, 0), up(0, 0, 1);  // right = forward x up
  return (fwd + ((c + 0.5) - 0.5 * o.width) / f * right - ((r + 0.5) - 0.5 * o.height) / f * up).normalized();
}

int px(const RenderedView& v, int c, int r, int k) {
  return v.bgr[(static_cast<std::size_t>(r) * v.width + c) * 3 + k];
}

ViewCamera camera() {
  ViewCamera c;
  c.position = Eigen::Vector3d::Zero();
  c.forward = {1, 0, 0};
  c.up = {0, 0, 1};
  return c;
}

TEST(RenderView, WallShadingMatchesHeadlightFormula) {
  RenderViewOptions o;
  o.width = 64;
  o.height = 48;
  const RenderedView v = render_view(wall(1.0, 1.0), {}, camera(), o);
  ASSERT_EQ(v.bgr.size(), 64u * 48u * 3u);
  EXPECT_EQ(v.blade_pixels, 64u * 48u);
  for (int r = 0; r < o.height; ++r)
    for (int c = 0; c < o.width; ++c) {
      const double g = 40.0 + 190.0 * std::abs(ray(o, c, r).x());  // n = -x
      for (int k = 0; k < 3; ++k) ASSERT_NEAR(px(v, c, r, k), g, 1.0) << c << " " << r;
    }
}

// A sphere of radius 0.2 at distance 1: a ray enters it iff its angle to the centre has sine < 0.2.
TEST(RenderView, SphereOverlayCoversExactlyItsAngularDisc) {
  RenderViewOptions o;
  o.width = 80;
  o.height = 60;
  o.envelope_alpha = 0.5;
  o.palette_rgb = {200, 100, 0};
  SuperEllipsoid s;
  s.center = {1, 0, 0};
  s.semi_axes = {0.2, 0.2, 0.2};
  const RenderedView v = render_view(TriangleMesh{}, {s}, camera(), o);
  EXPECT_EQ(v.blade_pixels, 0u);
  std::size_t inside = 0;
  for (int r = 0; r < o.height; ++r)
    for (int c = 0; c < o.width; ++c) {
      const double sin_t = std::sqrt(std::max(0.0, 1.0 - ray(o, c, r).x() * ray(o, c, r).x()));
      if (std::abs(sin_t - 0.2) < 1e-3) continue;
      const bool in = sin_t < 0.2;
      inside += in;
      const int want_b = in ? std::lround(0.5 * kViewBackground[0] + 0.5 * 0) : kViewBackground[0];
      const int want_r = in ? std::lround(0.5 * kViewBackground[2] + 0.5 * 200) : kViewBackground[2];
      ASSERT_EQ(px(v, c, r, 0), want_b) << c << " " << r;
      ASSERT_EQ(px(v, c, r, 2), want_r) << c << " " << r;
    }
  EXPECT_GT(inside, 50u);
  EXPECT_NEAR(static_cast<double>(v.envelope_pixels), static_cast<double>(inside), 12.0);
}

TEST(RenderView, EnvelopeBehindTheBladeIsHidden) {
  RenderViewOptions o;
  o.width = 40;
  o.height = 30;
  SuperEllipsoid s;
  s.center = {2, 0, 0};
  s.semi_axes = {0.3, 0.3, 0.3};
  EXPECT_EQ(render_view(wall(1.0, 2.0), {s}, camera(), o).envelope_pixels, 0u);
  s.center = {0.5, 0, 0};
  s.semi_axes = {0.1, 0.1, 0.1};
  const RenderedView v = render_view(wall(1.0, 2.0), {s}, camera(), o);
  EXPECT_GT(v.envelope_pixels, 0u);
  EXPECT_EQ(v.blade_pixels, 40u * 30u);
  // Centre pixel: the wall's grey tinted with palette colour 0 (31, 119, 180) at alpha 0.35.
  const double g = 40.0 + 190.0 * std::abs(ray(o, 20, 15).x());
  EXPECT_NEAR(px(v, 20, 15, 2), 0.65 * g + 0.35 * 31, 1.0);
  EXPECT_NEAR(px(v, 20, 15, 0), 0.65 * g + 0.35 * 180, 1.0);
}

TEST(RayEnterSuperellipsoid, ClosedForms) {
  SuperEllipsoid s;
  s.center = {1, 0, 0};
  s.semi_axes = {0.2, 0.2, 0.2};
  // Sphere: t = b.d - sqrt(r^2 - |b|^2 + (b.d)^2) for a ray with offset.
  const Eigen::Vector3d o(0, 0.1, 0), d(1, 0, 0);
  EXPECT_NEAR(ray_enter_superellipsoid(s, o, d), 1.0 - std::sqrt(0.04 - 0.01), 1e-9);
  EXPECT_LT(ray_enter_superellipsoid(s, Eigen::Vector3d(0, 0.3, 0), d), 0.0);
  EXPECT_LT(ray_enter_superellipsoid(s, Eigen::Vector3d(2, 0, 0), d), 0.0);  // behind
  EXPECT_EQ(ray_enter_superellipsoid(s, Eigen::Vector3d(1, 0, 0), d), 0.0);  // inside
  // Box-like n = 4, rotated: along its local X axis it is entered at distance - a.
  s.exponent = 4;
  s.semi_axes = {0.3, 0.1, 0.05};
  s.rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d ax = s.rotation.col(0);
  EXPECT_NEAR(ray_enter_superellipsoid(s, s.center - 2.0 * ax, ax), 2.0 - 0.3, 1e-9);
  // Any hit lies on the surface.
  const Eigen::Vector3d o2 = s.center + Eigen::Vector3d(-1, 0.3, 0.01), d2 = (s.center - o2).normalized();
  const double t = ray_enter_superellipsoid(s, o2, d2);
  ASSERT_GT(t, 0.0);
  EXPECT_NEAR(s.sigma(o2 + t * d2), 0.0, 1e-8);
}

TEST(RenderView, DeterministicAndBadArguments) {
  SuperEllipsoid s;
  s.center = {0.5, 0.05, 0};
  s.semi_axes = {0.1, 0.05, 0.02};
  s.exponent = 2;
  EXPECT_EQ(render_view(wall(1.0, 1.0), {s}, camera()).bgr, render_view(wall(1.0, 1.0), {s}, camera()).bgr);
  RenderViewOptions o;
  o.width = 2;
  EXPECT_THROW(render_view(wall(1, 1), {}, camera(), o), std::invalid_argument);
  ViewCamera c = camera();
  c.up = c.forward;
  EXPECT_THROW(render_view(wall(1, 1), {}, c), std::invalid_argument);
}

TEST(TipCamera, LooksAlongVelocity) {
  const ViewCamera c = tip_camera({1, 2, 3}, {0, 2, 0});
  EXPECT_EQ(c.position, Eigen::Vector3d(1, 2, 3));
  EXPECT_NEAR((c.forward - Eigen::Vector3d(0, 1, 0)).norm(), 0.0, 1e-15);
  EXPECT_EQ(c.up, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(tip_camera({0, 0, 0}, {0, 0, -1}).up, Eigen::Vector3d::UnitX());
  EXPECT_EQ(tip_camera({0, 0, 0}, {0, 0, 0}, {0, 3, 0}).forward, Eigen::Vector3d(0, 1, 0));
}

}  // namespace
}  // namespace fg

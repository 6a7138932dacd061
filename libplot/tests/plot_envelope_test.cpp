#include "plot/plot_envelope.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "plot_test_util.hpp"

namespace fg {
namespace {

// Two ellipsoids (n = 1, so the silhouette has a closed form) and points on their surfaces.
struct Scene {
  std::vector<SuperEllipsoid> envelope;
  PointCloud cloud;
  Eigen::Vector3d lone{0.0, 0.0, 0.0};  // a point outside both, label 1
};

Scene make_scene() {
  Scene s;
  SuperEllipsoid a;
  a.center = {0.50, 0.10, 0.30};
  a.rotation = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  a.semi_axes = {0.040, 0.020, 0.006};
  a.exponent = 1.0;
  SuperEllipsoid b = a;
  b.center = {0.56, 0.16, 0.31};
  b.rotation = Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  b.exponent = 2.0;
  s.envelope = {a, b};
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  for (int k = 0; k < 2; ++k)
    for (int i = 0; i < 400; ++i) {
      Eigen::Vector3d d(g(rng), g(rng), g(rng));
      const SuperEllipsoid& se = s.envelope[k];
      // Scale a local direction onto the surface: level is homogeneous of degree 2n.
      const Eigen::Vector3d q = d.cwiseProduct(se.semi_axes);
      const Eigen::Vector3d p0 = se.center + se.rotation * q;
      const double lev = se.level(p0);
      s.cloud.points.push_back(se.center + se.rotation * (q / std::pow(lev, 1.0 / (2.0 * se.exponent))));
      s.cloud.labels.push_back(k);
    }
  s.lone = {0.44, 0.20, 0.36};
  s.cloud.points.push_back(s.lone);
  s.cloud.labels.push_back(1);
  return s;
}

TEST(PlotEnvelope, SizeNotBlankAndPanels) {
  const Scene s = make_scene();
  PlotEnvelopeOptions opt;
  opt.width = 1200;
  opt.height = 900;
  const Figure f = plot_envelope(s.cloud, s.envelope, nullptr, opt);
  test::dump("envelope", f.image);
  EXPECT_EQ(f.image.width, 1200);
  EXPECT_EQ(f.image.height, 900);
  ASSERT_EQ(f.image.bgr.size(), 1200u * 900u * 3u);
  EXPECT_GT(test::distinct_colors(f.image), 50u);
  EXPECT_GT(test::non_background(f.image), 20000u);
  for (const char* name : {"XY", "XZ", "YZ", "oblique"}) {
    const PanelMap& p = f.panel(name);
    // Left and bottom axis lines are black.
    EXPECT_EQ(f.image.at(p.x, p.y + p.height / 2), kAxis) << name;
    EXPECT_EQ(f.image.at(p.x + p.width / 2, p.y + p.height), kAxis) << name;
    // Equal aspect: one metre is the same number of pixels along u and v.
    EXPECT_NEAR(p.width / (p.u_hi - p.u_lo), p.height / (p.v_hi - p.v_lo), 1e-6) << name;
  }
}

TEST(PlotEnvelope, LonePointHasItsClusterColour) {
  const Scene s = make_scene();
  const Figure f = plot_envelope(s.cloud, s.envelope);
  for (const char* name : {"XY", "XZ", "YZ", "oblique"}) {
    const Eigen::Vector2i px = f.panel(name).pixel(s.lone);
    EXPECT_EQ(f.image.at(px[0], px[1]), cluster_color(1)) << name;
  }
}

// The outline of an ellipsoid x^T M x <= 1 (M^-1 = R diag(a^2, b^2, c^2) R^T) reaches, in view
// direction d, the point c + M^-1 d / sqrt(d^T M^-1 d): an independent closed form.
TEST(PlotEnvelope, EllipsoidOutlinePassesThroughSupportPoints) {
  const Scene s = make_scene();
  PointCloud empty;
  const Figure f = plot_envelope(empty, {s.envelope[0]});
  const SuperEllipsoid& se = s.envelope[0];
  const Eigen::Matrix3d minv =
      se.rotation * se.semi_axes.cwiseProduct(se.semi_axes).asDiagonal() * se.rotation.transpose();
  int checked = 0;
  for (const char* name : {"XY", "XZ", "YZ", "oblique"}) {
    const PanelMap& p = f.panel(name);
    for (int k = 0; k < 8; ++k) {
      const double t = k * 3.14159265358979 / 4;
      const Eigen::Vector3d d =
          std::cos(t) * p.view.row(0).transpose() + std::sin(t) * p.view.row(1).transpose();
      const Eigen::Vector3d q = se.center + minv * d / std::sqrt(d.dot(minv * d));
      EXPECT_TRUE(test::color_near(f.image, p.pixel(q), outline_color(0), 1, 60)) << name << " k " << k;
      ++checked;
    }
    // The centre is inside the outline, away from it.
    EXPECT_FALSE(test::color_near(f.image, p.pixel(se.center), outline_color(0), 3, 60)) << name;
  }
  EXPECT_EQ(checked, 32);
}

TEST(PlotEnvelope, MeshIsDrawnUnderneath) {
  TriangleMesh m;
  m.vertices = {{0.45, 0.05, 0.25}, {0.60, 0.05, 0.25}, {0.45, 0.20, 0.25}};
  m.triangles = {{0, 1, 2}};
  PointCloud empty;
  const Scene s = make_scene();
  const Figure f = plot_envelope(empty, {s.envelope[0]}, &m);
  test::dump("envelope_mesh", f.image);
  const PanelMap& p = f.panel("XY");
  // Just inside the triangle's right-angle corner, far from the outline: grey, not white.
  const Eigen::Vector2i px = p.pixel(Eigen::Vector3d(0.452, 0.19, 0.25));
  const Color c = f.image.at(px[0], px[1]);
  EXPECT_NE(c, kBackground);
  EXPECT_NEAR(c.r, c.g, 16);
  EXPECT_GT(c.g, 150);
}

TEST(PlotEnvelope, DeterministicPng) {
  const Scene s = make_scene();
  const std::string a = encode_png(plot_envelope(s.cloud, s.envelope).image);
  const std::string b = encode_png(plot_envelope(s.cloud, s.envelope).image);
  EXPECT_EQ(a, b);
  ASSERT_GT(a.size(), 8u);
  EXPECT_EQ(a.substr(1, 3), "PNG");
  // Lossless: decoding gives back the pixels.
  const Figure f = plot_envelope(s.cloud, s.envelope);
  const cv::Mat d = cv::imdecode(std::vector<uchar>(a.begin(), a.end()), cv::IMREAD_COLOR);
  ASSERT_EQ(d.cols, f.image.width);
  ASSERT_EQ(d.rows, f.image.height);
  EXPECT_EQ(0, std::memcmp(d.data, f.image.bgr.data(), f.image.bgr.size()));
}

TEST(PlotEnvelope, BadArguments) {
  const Scene s = make_scene();
  PointCloud bad = s.cloud;
  bad.labels.pop_back();
  EXPECT_THROW(plot_envelope(bad, s.envelope), std::invalid_argument);
  EXPECT_THROW(plot_envelope(PointCloud{}, {}), std::invalid_argument);
  PlotEnvelopeOptions small;
  small.width = 100;
  EXPECT_THROW(plot_envelope(s.cloud, s.envelope, nullptr, small), std::invalid_argument);
}

}  // namespace
}  // namespace fg

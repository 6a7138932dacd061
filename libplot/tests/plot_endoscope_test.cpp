#include "plot/plot_endoscope.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/videoio.hpp>

#include "formats/error.hpp"
#include "plot/render_view.hpp"
#include "plot_test_util.hpp"

namespace fg {
namespace {

Image solid(int w, int h, Color c) {
  Image f;
  f.width = w;
  f.height = h;
  for (int i = 0; i < w * h; ++i) f.bgr.insert(f.bgr.end(), {c.b, c.g, c.r});
  return f;
}

TEST(TipSamples, SpreadAndVelocity) {
  Table t;
  t.columns = {"t", "x", "y", "z"};
  for (int i = 0; i < 11; ++i) t.rows.push_back({0.1 * i, 0.5 + 0.02 * i, 0.0, 0.3 - 0.01 * i});
  const auto s = tip_samples(t, 3, "a.csv");
  ASSERT_EQ(s.size(), 3u);
  EXPECT_DOUBLE_EQ(s[0].t, 0.0);
  EXPECT_DOUBLE_EQ(s[1].t, 0.5);
  EXPECT_DOUBLE_EQ(s[2].t, 1.0);
  for (const TipSample& x : s) EXPECT_NEAR((x.velocity - Eigen::Vector3d(0.2, 0.0, -0.1)).norm(), 0.0, 1e-12);
  t.columns = {"t", "x", "y", "z", "vx", "vy", "vz"};
  for (auto& r : t.rows) r.insert(r.end(), {1.0, 2.0, 3.0});
  EXPECT_EQ(tip_samples(t, 1, "a.csv")[0].velocity, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(tip_samples(t, 1, "a.csv")[0].t, t.rows[5][0]);
  EXPECT_THROW(tip_samples(t, 0, "a.csv"), std::invalid_argument);
  t.columns[1] = "q";
  EXPECT_THROW(tip_samples(t, 2, "a.csv"), InputError);
}

TEST(EndoscopeStrip, FramesLandWhereThePanelsSay) {
  const std::vector<Color> cols{{200, 30, 30}, {30, 200, 30}, {30, 30, 200}, {200, 200, 30}, {30, 200, 200}};
  std::vector<Image> frames;
  std::vector<std::string> labels;
  for (std::size_t i = 0; i < cols.size(); ++i) {
    frames.push_back(solid(64, 48, cols[i]));
    labels.push_back("t = " + std::to_string(i) + " s");
  }
  const Figure f = plot_endoscope_strip(frames, labels);
  test::dump("endoscope_strip", f.image);
  ASSERT_EQ(f.panels.size(), 5u);
  for (std::size_t i = 0; i < cols.size(); ++i) {
    const PanelMap& p = f.panel("frame" + std::to_string(i));
    EXPECT_EQ(f.image.at(p.x, p.y), cols[i]);
    EXPECT_EQ(f.image.at(p.x + 63, p.y + 47), cols[i]);
    EXPECT_EQ(f.image.at(p.x - 1, p.y + 10), kAxis);  // frame border
  }
  EXPECT_GT(f.panel("frame4").y, f.panel("frame0").y);  // 4 columns: the fifth wraps
  EXPECT_THROW(plot_endoscope_strip(frames, {"one"}), std::invalid_argument);
  frames[1] = solid(10, 10, cols[0]);
  EXPECT_THROW(plot_endoscope_strip(frames, labels), std::invalid_argument);
}

// Every super-ellipsoid has a swatch in the legend: rows wrap at the figure's width, and the
// figure grows by a row for each.
TEST(EndoscopeStrip, LegendListsEverySuperEllipsoidInRows) {
  const std::vector<Image> frames{solid(64, 48, Color{10, 10, 10})};
  auto swatches = [&](const Figure& f, Color c) {  // pixels of colour c below the frame
    long n = 0;
    for (int y = f.panel("frame0").y + 60; y < f.image.height; ++y)
      for (int x = 0; x < f.image.width; ++x) n += f.image.at(x, y) == c;
    return n;
  };
  EndoscopeStripOptions few, many;
  few.envelope_colors = {{250, 0, 0}, {0, 250, 0}};
  for (int k = 0; k < 20; ++k) many.envelope_colors.push_back(Color{static_cast<std::uint8_t>(100 + 5 * k), 7, 9});
  const Figure a = plot_endoscope_strip(frames, {"t"}, few), b = plot_endoscope_strip(frames, {"t"}, many);
  EXPECT_EQ(a.image.width, b.image.width);
  EXPECT_GE(b.image.height, a.image.height + 3 * 22);  // 21 entries on at least 4 more rows than 3 entries
  for (const Color& c : many.envelope_colors) EXPECT_GT(swatches(b, c), 200) << int(c.r);  // a 21 x 14 box each
}

TEST(EndoscopeVideo, WritesAllFramesOrNothing) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "fg_plot_video_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "v.avi").string();
  std::filesystem::remove(path);
  std::vector<Image> frames{solid(64, 48, {200, 30, 30}), solid(64, 48, {30, 200, 30}),
                            solid(64, 48, {30, 30, 200})};
  const bool ok = write_endoscope_video(frames, path);
  if (!ok) {
    EXPECT_FALSE(std::filesystem::exists(path));
    GTEST_SKIP() << "OpenCV has no MJPG writer here";
  }
  cv::VideoCapture cap(path);
  ASSERT_TRUE(cap.isOpened());
  int n = 0;
  cv::Mat m;
  while (cap.read(m)) {
    ASSERT_EQ(m.cols, 64);
    ASSERT_EQ(m.rows, 48);
    ++n;
  }
  EXPECT_EQ(n, 3);
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().rfind(".tmp-", 0), std::string::npos) << "temporary left";
  EXPECT_THROW(write_endoscope_video(frames, "-"), InputError);
}

// plot_endoscope = render_view per shot (cluster colours when none given) + the strip, with each
// frame's pixel counts: a camera facing a sphere counts its pixels, one facing away none.
TEST(PlotEndoscope, RendersEachShotAndCountsTheEnvelope) {
  TriangleMesh wall;
  wall.vertices = {{2, -1, -1}, {2, 1, -1}, {2, 1, 1}, {2, -1, 1}};
  wall.triangles = {{0, 2, 1}, {0, 3, 2}};
  SuperEllipsoid s;
  s.center = {1, 0, 0};
  s.semi_axes = {0.2, 0.2, 0.2};
  s.exponent = 1;
  std::vector<EndoscopeShot> shots(2);
  shots[0].camera.forward = {1, 0, 0};
  shots[1].t = 0.5;
  shots[1].camera.forward = {-1, 0, 0};
  RenderViewOptions ro;
  ro.width = 64;
  ro.height = 48;
  const EndoscopeFigure f = plot_endoscope(wall, {s}, shots, ro);
  ASSERT_EQ(f.frames.size(), 2u);
  EXPECT_GT(f.envelope_pixels[0], 100u);
  EXPECT_GT(f.blade_pixels[0], f.envelope_pixels[0]);
  EXPECT_EQ(f.envelope_pixels[1], 0u);
  EXPECT_EQ(f.blade_pixels[1], 0u);
  EXPECT_EQ(f.frames_showing_envelope(), 1u);
  // The same as the steps by hand, with the palette's first colour.
  ro.palette_rgb = {cluster_color(0).r, cluster_color(0).g, cluster_color(0).b};
  const RenderedView v = render_view(wall, {s}, shots[0].camera, ro);
  EXPECT_EQ(f.frames[0].bgr, v.bgr);
  EndoscopeStripOptions so;
  so.envelope_colors = {cluster_color(0)};
  const Figure strip = plot_endoscope_strip(f.frames, {"t = 0 s", "t = 0.5 s"}, so);
  EXPECT_EQ(encode_png(strip.image), encode_png(f.image));
}

}  // namespace
}  // namespace fg

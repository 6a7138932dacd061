#include "plot/plot_trajectories.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "formats/error.hpp"
#include "plot_test_util.hpp"

namespace fg {
namespace {

constexpr double kPi = 3.14159265358979323846;

Reference line_reference(int n) {
  Reference r;
  for (int i = 0; i < n; ++i) {
    const double t = 2.0 * i / (n - 1);
    r.t.push_back(t);
    r.x.push_back(0.4 + 0.1 * t);
    r.y.push_back(0.0);
    r.z.push_back(0.3);
  }
  return r;
}

// A detour of amplitude `amp` along `dir` (peaks at t = 1, exactly a sample), ending offset by `end`.
TrajectorySeries bump(const std::string& name, const Reference& r, const Eigen::Vector3d& dir, double amp,
                      const Eigen::Vector3d& end) {
  TrajectorySeries s;
  s.name = name;
  for (std::size_t i = 0; i < r.t.size(); ++i) {
    const Eigen::Vector3d pr(r.x[i], r.y[i], r.z[i]);
    const double t = r.t[i];
    s.t.push_back(t);
    s.reference.push_back(pr);
    s.position.push_back(pr + amp * std::sin(kPi * t / 2.0) * dir + (t / 2.0) * end);
  }
  return s;
}

struct Scene {
  std::vector<SuperEllipsoid> envelope;
  Reference ref = line_reference(41);
  std::vector<TrajectorySeries> safe;
  std::vector<double> amp{0.04, 0.08, 0.06};
};

Scene make_scene() {
  Scene s;
  SuperEllipsoid se;
  se.center = {0.5, 0.0, 0.3};
  se.semi_axes = {0.03, 0.03, 0.01};
  se.exponent = 2.0;
  s.envelope = {se};
  s.safe = {bump("fg-hocbf", s.ref, {0, 1, 0}, s.amp[0], {0, 0.012, 0}),
            bump("hocbf", s.ref, {0, -1, 0}, s.amp[1], {0, -0.03, 0}),
            bump("apf", s.ref, {0, 0, 1}, s.amp[2], {0, -0.012, 0.01})};
  return s;
}

TEST(PlotTrajectories, DetourIsTheLargestDeviation) {
  const Scene s = make_scene();
  // sin peaks at the middle sample; the end offset grows linearly and stays below the peak.
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d end = s.safe[i].position.back() - s.safe[i].reference.back();
    double brute = 0.0;
    for (std::size_t k = 0; k < s.safe[i].t.size(); ++k)
      brute = std::max(brute, std::sqrt((s.safe[i].position[k] - s.safe[i].reference[k]).squaredNorm()));
    EXPECT_DOUBLE_EQ(detour_length(s.safe[i]), brute);
    EXPECT_GT(brute, s.amp[i] - 1e-12);
    EXPECT_LT(brute, s.amp[i] + end.norm());
  }
}

TEST(PlotTrajectories, SeriesFromTable) {
  const Reference ref = line_reference(5);
  Table t;
  t.columns = {"t", "x", "y", "z"};
  t.rows = {{0.25, 0.5, 0.1, 0.3}, {1.3, 0.6, 0.0, 0.3}, {5.0, 0.7, 0.0, 0.3}};
  const TrajectorySeries a = series_from_table(t, "apf", ref, "a.csv");
  ASSERT_EQ(a.t.size(), 3u);
  // Linear reference: interpolation is exact; held at the end value after t = 2.
  EXPECT_NEAR(a.reference[0].x(), 0.4 + 0.1 * 0.25, 1e-15);
  EXPECT_NEAR(a.reference[1].x(), 0.4 + 0.1 * 1.3, 1e-15);
  EXPECT_NEAR(a.reference[2].x(), 0.6, 1e-15);
  EXPECT_EQ(a.position[0], Eigen::Vector3d(0.5, 0.1, 0.3));
  t.columns = {"t", "x", "y", "z", "xr", "yr", "zr"};
  t.rows = {{0.0, 0.5, 0.1, 0.3, 9, 8, 7}, {1.0, 0.5, 0.1, 0.3, 9, 8, 6}};
  const TrajectorySeries b = series_from_table(t, "apf", ref, "a.csv");
  EXPECT_EQ(b.reference[0], Eigen::Vector3d(9, 8, 7));
  // Refused: one row, vx without vy and vz, a time span or a coordinate beyond the plotting range.
  auto error_of = [&](const Table& bad) {
    try {
      series_from_table(bad, "apf", ref, "a.csv");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  Table one;
  one.columns = {"t", "x", "y", "z"};
  one.rows = {{0.0, 0.5, 0.1, 0.3}};
  EXPECT_EQ(error_of(one), "a.csv: need at least 2 rows, got 1");
  Table vx = one;
  vx.columns.push_back("vx");
  vx.rows = {{0.0, 0.5, 0.1, 0.3, 0}, {1.0, 0.5, 0.1, 0.3, 0}};
  EXPECT_EQ(error_of(vx), "a.csv: header: vx, vy, vz come together or not at all");
  Table span = one;
  span.rows = {{0.0, 0.5, 0.1, 0.3}, {1e9, 0.5, 0.1, 0.3}};
  EXPECT_EQ(error_of(span), "a.csv: t spans 0 .. 1e+09 s, outside the plotting range (|t| <= 1e+06 s)");
  Table far = one;
  far.rows = {{0.0, 0.5, 0.1, 0.3}, {1.0, 1e308, 0.1, 0.3}};
  EXPECT_EQ(error_of(far), "a.csv: row 1: coordinate 1e+308 m is outside the plotting range (|c| <= 1e+06 m)");
  t.columns = {"t", "x", "z"};
  t.rows = {{0.0, 0.5, 0.3}};
  try {
    series_from_table(t, "apf", ref, "a.csv");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("a.csv: header: missing column 'y'"), std::string::npos);
  }
  t.columns = {"t", "x", "y", "z"};
  t.rows.clear();
  EXPECT_THROW(series_from_table(t, "apf", ref, "a.csv"), InputError);
}

TEST(PlotTrajectories, KnownPixels) {
  const Scene s = make_scene();
  const TrajectoryFigure f = plot_trajectories(s.envelope, s.ref, s.safe);
  test::dump("trajectories", f.image);
  EXPECT_EQ(f.image.width, 1600);
  EXPECT_EQ(f.image.height, 1250);
  EXPECT_GT(test::distinct_colors(f.image), 50u);
  EXPECT_GT(test::non_background(f.image), 30000u);
  ASSERT_EQ(f.colors.size(), 3u);
  EXPECT_EQ(f.colors[0], method_color("fg-hocbf", 0));
  EXPECT_EQ(f.colors[1], method_color("hocbf", 1));
  EXPECT_NE(f.colors[0], f.colors[1]);
  for (const char* name : {"3d", "top", "detour", "error"}) {
    const PanelMap& p = f.panel(name);
    EXPECT_EQ(f.image.at(p.x, p.y + p.height / 3), kAxis) << name;
    EXPECT_EQ(f.image.at(p.x + p.width / 3, p.y + p.height), kAxis) << name;
  }
  for (const char* name : {"3d", "top"})
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector2i px = f.panel(name).pixel(s.safe[i].position.back());
      EXPECT_EQ(f.image.at(px[0], px[1]), f.colors[i]) << name << " " << i;
    }
  const PanelMap& bars = f.panel("detour");
  for (int i = 0; i < 3; ++i) {
    const double d = f.detour[i];
    EXPECT_DOUBLE_EQ(d, detour_length(s.safe[i]));
    const Eigen::Vector2i mid = bars.pixel(i + 0.5, d / 2);
    EXPECT_EQ(f.image.at(mid[0], mid[1]), f.colors[i]);
    const Eigen::Vector2i top = bars.pixel(i + 0.5, d);
    EXPECT_EQ(f.image.at(top[0], top[1] + 3), f.colors[i]);  // bar reaches its value...
    EXPECT_NE(f.image.at(top[0], top[1] - 3), f.colors[i]);  // ...and stops there
  }
  const PanelMap& err = f.panel("error");
  for (int i = 0; i < 3; ++i) {
    const double e = (s.safe[i].position.back() - s.safe[i].reference.back()).norm();
    const Eigen::Vector2i px = err.pixel(s.safe[i].t.back(), e);
    EXPECT_EQ(f.image.at(px[0], px[1]), f.colors[i]) << i;
  }
}

TEST(PlotTrajectories, DeterministicAndBadArguments) {
  const Scene s = make_scene();
  EXPECT_EQ(encode_png(plot_trajectories(s.envelope, s.ref, s.safe).image),
            encode_png(plot_trajectories(s.envelope, s.ref, s.safe).image));
  EXPECT_THROW(plot_trajectories(s.envelope, s.ref, {}), std::invalid_argument);
  EXPECT_THROW(plot_trajectories(s.envelope, Reference{}, s.safe), std::invalid_argument);
  std::vector<TrajectorySeries> bad = s.safe;
  bad[1].position.pop_back();
  EXPECT_THROW(plot_trajectories(s.envelope, s.ref, bad), std::invalid_argument);
}

// The caller's method -> colour table colours the series; names not in it take the palette
// without the table's colours.
TEST(PlotTrajectories, MethodColoursComeFromTheCaller) {
  const Scene s = make_scene();
  PlotTrajectoriesOptions opt;
  const Color red{214, 39, 40}, orange{255, 127, 14};
  opt.method_colors = {{"hocbf", red}, {"apf", orange}};
  const TrajectoryFigure f = plot_trajectories(s.envelope, s.ref, s.safe, opt);
  EXPECT_EQ(f.colors[1], red);
  EXPECT_EQ(f.colors[2], orange);
  EXPECT_NE(f.colors[0], orange);  // fg-hocbf is not in the table: the palette skips orange
  EXPECT_EQ(f.colors[0], method_color("fg-hocbf", 0, opt.method_colors));
  // The tip's end disc in the top panel has the series' colour.
  const Eigen::Vector2i px = f.panel("top").pixel(s.safe[1].position.back());
  EXPECT_TRUE(test::color_near(f.image, px, red, 1, 0));
  EXPECT_EQ(method_color("x", 0), orange);  // no table: the palette from its first colour
}

// Fig. 7's legend: a long method name with its detour stays inside the picture (it ran off the
// right edge at a fixed 240-pixel legend column: "fg-hocbf-paper (119.1 mm)").
TEST(PlotTrajectories, LegendFitsLongNames) {
  Scene s = make_scene();
  s.safe[0].name = "fg-hocbf-paper";
  s.safe[1].name = "a-rather-long-method-name";
  for (const int width : {1600, 1200}) {
    PlotTrajectoriesOptions opt;
    opt.width = width;
    const TrajectoryFigure f = plot_trajectories(s.envelope, s.ref, s.safe, opt);
    test::dump("trajectories_long_names", f.image);
    int rightmost = 0;
    for (int r = 0; r < f.image.height; ++r)
      for (int c = 0; c < f.image.width; ++c)
        if (f.image.at(c, r) != kBackground) rightmost = std::max(rightmost, c);
    EXPECT_LT(rightmost, f.image.width - 8) << width;
    // The panels moved left to make room, and none reaches into the legend column.
    EXPECT_LT(f.panel("top").x + f.panel("top").width, f.image.width - 240) << width;
  }
}

}  // namespace
}  // namespace fg

#include "plot/plot_sweep.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "formats/error.hpp"
#include "plot_test_util.hpp"

namespace fg {
namespace {

std::vector<SweepRow> make_rows() {
  std::vector<SweepRow> rows;
  for (const char* mesh : {"blade-a", "blade-b"})
    for (int k = 2; k <= 8; k += 2) {
      // Volumes shrink like 1/K; the three methods are 0.2 decades apart.
      const double base = (mesh[6] == 'a' ? 2e-3 : 5e-4) / k;
      rows.push_back({mesh, "spheres", double(k), base * 2.5});
      rows.push_back({mesh, "mvse", double(k), base * 1.6});
      rows.push_back({mesh, "fg-normal-kmeans", double(k), base});
    }
  return rows;
}

TEST(ReadSweepTable, ParsesAndIgnoresOtherColumns) {
  std::istringstream in(
      "# made by "
      "hand\n\nmesh,method,k,alpha,total_volume,time_s\nb,fg,6,0.37,1.5e-5,1.2\nb,mvse,6,0,2e-5,3\n");
  const auto rows = read_sweep_table(in, "t.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1].method, "mvse");
  EXPECT_EQ(rows[0].k, 6);
  EXPECT_EQ(rows[0].total_volume, 1.5e-5);
}

std::string error_of(const std::string& text) {
  std::istringstream in(text);
  try {
    read_sweep_table(in, "t.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ReadSweepTable, ErrorsNameTheLine) {
  EXPECT_EQ(error_of("mesh,method,total_volume\nb,fg,1\n"), "t.csv: header: missing column 'k'");
  EXPECT_EQ(error_of("mesh,method,k,total_volume\nb,fg,x,1\n"), "t.csv: line 2: k: not a number 'x'");
  EXPECT_EQ(error_of("mesh,method,k,total_volume\nb,fg,2,0\n"),
            "t.csv: line 2: total_volume must be > 0 (log axis), got 0");
  EXPECT_EQ(error_of("mesh,method,k,total_volume\nb,fg,2.5,1\n"),
            "t.csv: line 2: k must be an integer >= 1, got 2.5");
  EXPECT_EQ(error_of("mesh,method,k,total_volume\nb,fg,2\n"), "t.csv: line 2: expected 4 fields, got 3");
  EXPECT_EQ(error_of("mesh,method,k,total_volume\n"), "t.csv: no rows");
  EXPECT_EQ(error_of(""), "t.csv: no header row");
}

TEST(PlotSweep, PanelsPointsAndLogAxis) {
  const auto rows = make_rows();
  const Figure f = plot_sweep(rows);
  test::dump("sweep", f.image);
  EXPECT_EQ(f.image.width, 1400);
  EXPECT_EQ(f.image.height, 75 + 520);
  ASSERT_EQ(f.panels.size(), 2u);
  EXPECT_EQ(f.panels[0].name, "blade-a");
  EXPECT_GT(test::distinct_colors(f.image), 30u);
  // Methods sorted by name: fg-normal-kmeans 0, mvse 1, spheres 2; every marker's centre pixel is
  // exactly its method's colour (the curves here do not cross other methods' markers).
  const std::vector<std::string> methods{"fg-normal-kmeans", "mvse", "spheres"};
  for (const SweepRow& r : rows) {
    const PanelMap& p = f.panel(r.mesh);
    const int j = static_cast<int>(std::find(methods.begin(), methods.end(), r.method) - methods.begin());
    const Eigen::Vector2i px = p.pixel(r.k, r.total_volume);
    EXPECT_EQ(f.image.at(px[0], px[1]), method_color(r.method, j)) << r.mesh << " " << r.method << " " << r.k;
  }
  // Log axis: equal ratios are equal pixel distances.
  const PanelMap& p = f.panel("blade-a");
  EXPECT_NEAR(p.to_pixel(2, 1e-4)[1] - p.to_pixel(2, 1e-3)[1],
              p.to_pixel(2, 1e-5)[1] - p.to_pixel(2, 1e-4)[1], 1e-9);
  EXPECT_EQ(f.image.at(p.x, p.y + p.height / 3), kAxis);
  EXPECT_EQ(f.image.at(p.x + p.width / 3, p.y + p.height), kAxis);
}

TEST(PlotSweep, OneMeshAndErrors) {
  const auto rows = make_rows();
  PlotSweepOptions opt;
  opt.mesh = "blade-b";
  const Figure f = plot_sweep(rows, opt);
  ASSERT_EQ(f.panels.size(), 1u);
  EXPECT_EQ(f.panels[0].name, "blade-b");
  EXPECT_EQ(encode_png(f.image), encode_png(plot_sweep(rows, opt).image));
  opt.mesh = "nope";
  EXPECT_THROW(plot_sweep(rows, opt), InputError);
  EXPECT_THROW(plot_sweep({}), std::invalid_argument);
}

}  // namespace
}  // namespace fg

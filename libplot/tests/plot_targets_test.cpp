// plot_targets.hpp: the dwell found where the reference stands at a target, an unknown target
// refused, and the picture's first-within disc on the tolerance line.
#include "plot/plot_targets.hpp"

#include <gtest/gtest.h>

#include "formats/error.hpp"

namespace fg {
namespace {

// t 0..2 s at 0.01 s: the reference moves along x, stands at (0.1, 0, 0) over 1..1.5 s; the tip
// approaches it as 0.05 exp(-4 t) beside it.
Table table_with_dwell() {
  Table t;
  t.columns = {"t", "x", "y", "z", "xr", "yr", "zr"};
  for (int i = 0; i <= 200; ++i) {
    const double s = i * 0.01, xr = s < 1.0 ? 0.1 * s : s <= 1.5 + 1e-9 ? 0.1 : 0.1 + 0.1 * (s - 1.5);
    t.rows.push_back({s, 0.1, 0.05 * std::exp(-4 * s), 0.0, xr, 0.0, 0.0});
  }
  return t;
}

TEST(LocateDwells, WhereTheReferenceStands) {
  std::vector<InspectionTarget> tg(1);
  tg[0].position = Eigen::Vector3d(0.1, 0, 0);
  tg[0].dwell = 0.5;
  locate_dwells(tg, table_with_dwell(), "safe.csv");
  EXPECT_NEAR(tg[0].dwell_begin, 1.0, 1e-12);
  EXPECT_NEAR(tg[0].dwell_end, 1.5, 1e-12);
  tg[0].position = Eigen::Vector3d(0.3, 0, 0);
  EXPECT_THROW(locate_dwells(tg, table_with_dwell(), "safe.csv"), InputError);
  EXPECT_THROW(target_by_id(tg, 2, "report.json"), InputError);
}

TEST(PlotTargets, DiscOnTheToleranceLine) {
  const Table tab = table_with_dwell();
  std::vector<double> t;
  std::vector<Eigen::Vector3d> tip;
  for (const auto& r : tab.rows) {
    t.push_back(r[0]);
    tip.emplace_back(r[1], r[2], r[3]);
  }
  InspectionTarget tg;
  tg.position = Eigen::Vector3d(0.1, 0, 0);
  tg.tolerance = 0.001;
  tg.reached = true;
  tg.first_within_t = std::log(50.0) / 4;  // 0.05 exp(-4 t) = 0.001
  tg.dwell_begin = 1.0;
  tg.dwell_end = 1.5;
  const Figure fig = plot_targets(t, tip, {tg});
  const PanelMap& p = fig.panel("target1");
  const Eigen::Vector2i c = p.pixel(tg.first_within_t, 1.0);  // 1 mm
  EXPECT_EQ(fig.image.at(c.x(), c.y()), (Color{148, 0, 211}));
  EXPECT_THROW(plot_targets({0.0}, {tip[0]}, {tg}), std::invalid_argument);
}

}  // namespace
}  // namespace fg

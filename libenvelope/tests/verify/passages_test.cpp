// Oracle: a row of four thin boxes (plates) with known gaps, one of them offset so that the
// pair across it is closest past its end: only adjacent plates are neighbours, each narrowest
// gap is the plates' distance in closed form, and the centreline lies halfway between them.
#include "envelope/verify/passages.hpp"

#include <gtest/gtest.h>

#include "test_meshes.hpp"

namespace {

// Plates along y: plate i spans x [0, 0.1], z [0, 0.2], y [y_i, y_i + 0.004].
fg::TriangleMesh plates(const std::vector<double>& y) {
  fg::TriangleMesh m;
  for (double yi : y) fgtest::append_box(m, {0.0, yi, 0.0}, {0.1, yi + 0.004, 0.2}, 4);
  return m;
}

TEST(Passages, OnlyAdjacentPlatesAreNeighbours) {
  const std::vector<double> y = {0.0, 0.02, 0.05, 0.065};
  const fg::TriangleMesh m = plates(y);
  fg::PassageOptions opt;
  opt.centreline_stations = 9;
  opt.axis = {0, 0, 1};
  const fg::PassagesResult r = fg::measure_passages(m, {}, opt);
  EXPECT_EQ(r.blades, 4u);
  ASSERT_EQ(r.passages.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    const fg::Passage& p = r.passages[k];
    EXPECT_EQ(p.blade_a, k);
    EXPECT_EQ(p.blade_b, k + 1);
    const double gap = y[k + 1] - (y[k] + 0.004);
    EXPECT_NEAR(p.width, gap, 1e-12);
    EXPECT_NEAR(p.envelope_gap, gap, 1e-12);  // no envelope
    EXPECT_NEAR(p.narrowest_a.y(), y[k] + 0.004, 1e-12);
    EXPECT_NEAR(p.narrowest_b.y(), y[k + 1], 1e-12);
    EXPECT_NEAR(std::abs(p.axis.z()), 1.0, 1e-12);
    ASSERT_EQ(p.centreline.size(), 9u);
    for (std::size_t i = 0; i < p.centreline.size(); ++i) {
      const fg::CentrelinePoint& c = p.centreline[i];
      EXPECT_NEAR(c.point.y(), y[k] + 0.004 + 0.5 * gap, 1e-9);
      EXPECT_NEAR(c.width, gap, 1e-9);
      EXPECT_NEAR(c.clearance, 0.5 * gap, 1e-9);
      if (i > 0) {
        EXPECT_GT(c.point.z(), p.centreline[i - 1].point.z());
      }
    }
  }
}

TEST(Passages, EnvelopeGapIsTheFreePart) {
  const fg::TriangleMesh m = plates({0.0, 0.02});
  fg::SuperEllipsoid s;  // a sphere of radius 0.006 on plate 0's face: covers 0.006 of the 0.016 gap
  s.center = {0.05, 0.004, 0.1};
  s.semi_axes = {0.006, 0.006, 0.006};
  fg::PassageOptions opt;
  const fg::PassagesResult r = fg::measure_passages(m, {s}, opt);
  ASSERT_EQ(r.passages.size(), 1u);
  EXPECT_NEAR(r.passages[0].width, 0.016, 1e-12);
  // The narrowest gap is anywhere on the faces: free length 0.016 or 0.010 where the sphere is.
  EXPECT_LE(r.passages[0].envelope_gap, 0.016 + 1e-12);
  EXPECT_GE(r.passages[0].envelope_gap, 0.010 - 1e-9);
}

TEST(Passages, OneBladeHasNone) {
  EXPECT_TRUE(fg::measure_passages(plates({0.0}), {}).passages.empty());
  EXPECT_THROW(fg::measure_passages(fg::TriangleMesh{}, {}), std::invalid_argument);
}

}  // namespace

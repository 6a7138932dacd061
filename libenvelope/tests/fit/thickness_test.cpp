#include "envelope/thickness.hpp"

#include <gtest/gtest.h>

#include "synthetic_shell.hpp"

namespace {
using V = Eigen::Vector3d;

TEST(Thickness, TwoParallelFaces) {
  std::vector<V> P, N;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 20; ++j) {
      P.push_back(V(0.001 * i, 0.001 * j, 0.0025)), N.push_back(V(0, 0, 1));
      P.push_back(V(0.001 * i + 0.0005, 0.001 * j, -0.0025)), N.push_back(V(0, 0, -1));
    }
  const auto r = fg::measure_thickness(P, N);
  ASSERT_EQ(r.status, fg::ThicknessResult::Status::ok);
  EXPECT_NEAR(r.thickness, 0.005, 1e-12);
}

TEST(Thickness, OneFaceHasNoThickness) {
  std::vector<V> P, N;
  for (int i = 0; i < 30; ++i) P.push_back(V(0.01 * i, 0.003 * (i % 5), 0)), N.push_back(V(0, 0, 1));
  EXPECT_EQ(fg::measure_thickness(P, N).status, fg::ThicknessResult::Status::no_opposite_face);
  EXPECT_THROW(fg::measure_thickness({}, {}), std::invalid_argument);
}

TEST(Thickness, SyntheticShellWall) {
  const auto s = fgtest::make_shell();
  const auto r = fg::measure_thickness(s.points, s.normals);
  ASSERT_EQ(r.status, fg::ThicknessResult::Status::ok);
  EXPECT_NEAR(r.thickness, 0.003, 0.0005);
}
}  // namespace

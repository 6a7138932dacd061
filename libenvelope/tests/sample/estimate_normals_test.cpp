#include "envelope/estimate_normals.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <stdexcept>

#include "envelope/mesh.hpp"
#include "envelope/sample_mesh.hpp"

namespace {

// Points on an ellipsoid with semi-axes s; the true outward normal is grad = (x/a^2, ...).
TEST(EstimateNormals, EllipsoidNormalsAccurateAndOutward) {
  const Eigen::Vector3d s(0.3, 0.2, 0.1), c(0.5, -0.2, 0.4);
  std::mt19937_64 rng(4);
  std::normal_distribution<double> g;
  std::vector<Eigen::Vector3d> pts, truth;
  for (int i = 0; i < 4000; ++i) {
    const Eigen::Vector3d u = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const Eigen::Vector3d q = u.cwiseProduct(s);
    pts.push_back(c + q);
    truth.push_back(q.cwiseQuotient(s.cwiseProduct(s)).normalized());
  }
  const auto res = fg::estimate_normals(pts);
  ASSERT_EQ(res.normals.size(), pts.size());
  EXPECT_EQ(res.components, 1u);
  double worst = 1;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    EXPECT_NEAR(res.normals[i].norm(), 1.0, 1e-9);
    worst = std::min(worst, res.normals[i].dot(truth[i]));
  }
  EXPECT_GT(worst, std::cos(15.0 * M_PI / 180.0));  // all outward, within 15 degrees
  EXPECT_EQ(fg::estimate_normals(pts).normals, res.normals);  // deterministic
}

// A real thin blade: the cover samples (true face normals) with the normals dropped.
TEST(EstimateNormals, Rotor37OrientationMostlyAgreesWithTheMesh) {
  const std::string f = std::string(FG_SOURCE_DIR) + "/testdata/rotor37_blade.stl";
  if (!std::filesystem::exists(f)) GTEST_SKIP();
  fg::SampleOptions so;
  so.mode = fg::SampleMode::blue_noise;
  so.spacing = 0.0008;
  const auto s = fg::sample_mesh(fg::load_mesh(f), so);
  const auto res = fg::estimate_normals(s.cloud.points);
  std::size_t agree = 0, axis = 0;
  for (std::size_t i = 0; i < s.cloud.size(); ++i) {
    agree += res.normals[i].dot(s.cloud.normals[i]) > 0.0;
    axis += std::abs(res.normals[i].dot(s.cloud.normals[i])) > 0.5;
  }
  std::printf("rotor37: %zu of %zu unoriented normals within 60 degrees, %zu components\n", axis, s.cloud.size(), res.components);
  const double frac = double(agree) / s.cloud.size();
  std::printf("rotor37: %zu points, %.4f oriented like the mesh normal\n", s.cloud.size(), frac);
  EXPECT_GT(frac, 0.85);  // known weak spot: about 12% flipped on this thin blade
}

TEST(EstimateNormals, RejectsTooFewPointsAndSmallK) {
  EXPECT_THROW(fg::estimate_normals({{0, 0, 0}, {1, 0, 0}}), std::invalid_argument);
  fg::NormalEstimationOptions o;
  o.knn = 2;
  EXPECT_THROW(fg::estimate_normals({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, o), std::invalid_argument);
}

}  // namespace

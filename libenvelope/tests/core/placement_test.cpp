#include "envelope/core/placement.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "envelope/core/mesh.hpp"
#include "formats/error.hpp"

namespace {

fg::Placement random_placement(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  fg::Placement p;
  p.scale = std::exp(2.0 * u(rng));
  const Eigen::Quaterniond q(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized());
  p.transform.topLeftCorner<3, 3>() = q.toRotationMatrix();
  p.transform.topRightCorner<3, 1>() = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return p;
}

Eigen::Vector3d apply(const fg::Placement& p, const Eigen::Vector3d& x) {
  return p.transform.topLeftCorner<3, 3>() * (p.scale * x) + p.transform.topRightCorner<3, 1>();
}

fg::SuperEllipsoid random_superellipsoid(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  fg::SuperEllipsoid s;
  s.center = Eigen::Vector3d(u(rng), u(rng), u(rng));
  s.rotation =
      Eigen::Quaterniond(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
  s.semi_axes = Eigen::Vector3d(0.2 + 0.1 * u(rng), 0.1 + 0.05 * u(rng), 0.05 + 0.02 * u(rng));
  s.exponent = 1.0 + 1.5 * (u(rng) + 1.0);
  return s;
}

// Property: p inside s iff its placed image is inside the placed s, with the same level
// (sigma is invariant: q/s is the same number), on random points of 100 random cases.
TEST(Placement, SuperellipsoidHoldsThePlacedPoints) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int c = 0; c < 100; ++c) {
    const fg::SuperEllipsoid s = random_superellipsoid(rng);
    const fg::Placement p = random_placement(rng);
    const fg::SuperEllipsoid t = fg::place_superellipsoid(s, p);
    EXPECT_NO_THROW(t.validate());
    EXPECT_NEAR(t.volume(), s.volume() * std::pow(p.scale, 3), 1e-12 * t.volume());
    for (int k = 0; k < 50; ++k) {
      const Eigen::Vector3d x = s.center + 0.4 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      EXPECT_NEAR(t.level(apply(p, x)), s.level(x), 1e-9 * (1.0 + s.level(x)));
    }
  }
}

TEST(Placement, ComposeIsApplyingOneAfterTheOther) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int c = 0; c < 100; ++c) {
    const fg::Placement a = random_placement(rng), b = random_placement(rng);
    const fg::Placement ab = fg::compose_placements(a, b);
    const Eigen::Vector3d x(u(rng), u(rng), u(rng));
    EXPECT_LT((apply(ab, x) - apply(b, apply(a, x))).norm(), 1e-12 * (1.0 + apply(ab, x).norm()));
  }
}

TEST(Placement, EnvelopeRecordsAndSourceMove) {
  std::mt19937_64 rng(3);
  fg::EnvelopeFile env;
  for (int i = 0; i < 4; ++i) env.superellipsoids.push_back(fg::to_record(random_superellipsoid(rng), 10));
  const fg::Placement a = random_placement(rng), b = random_placement(rng);
  const fg::EnvelopeFile once = fg::place_envelope(env, a, "e.json");
  const fg::EnvelopeFile twice = fg::place_envelope(once, b, "e.json");
  const std::optional<fg::MeshSource> src = fg::read_source_json(twice.extra, "e.json");
  ASSERT_TRUE(src);
  EXPECT_TRUE(fg::same_placement(src->placement, fg::compose_placements(a, b)));
  double total = 0.0;
  for (std::size_t i = 0; i < env.superellipsoids.size(); ++i) {
    const fg::SuperEllipsoid s = fg::superellipsoid_from_record(env.superellipsoids[i]);
    const fg::SuperEllipsoid t = fg::superellipsoid_from_record(twice.superellipsoids[i]);
    EXPECT_LT((t.center - apply(b, apply(a, s.center))).norm(), 1e-12 * (1.0 + t.center.norm()));
    EXPECT_EQ(twice.superellipsoids[i].points, 10);
    total += twice.superellipsoids[i].volume;
  }
  EXPECT_DOUBLE_EQ(twice.total_volume, total);
  fg::Placement bad;
  bad.transform(0, 0) = 2.0;
  EXPECT_THROW(fg::place_envelope(env, bad, "e.json"), fg::InputError);
}

TEST(Placement, MeshIsPlacedAsTheLoaderPlacesIt) {
  std::mt19937_64 rng(9);
  const fg::TriangleMesh file =
      fg::load_mesh(std::string(FG_SOURCE_DIR) + "/testdata/naca4412_twisted_blade.stl");
  const fg::Placement p = random_placement(rng);
  const fg::TriangleMesh loaded = fg::load_mesh(
      std::string(FG_SOURCE_DIR) + "/testdata/naca4412_twisted_blade.stl", {p.scale, p.transform});
  const fg::TriangleMesh placed = fg::place_mesh(file, p);
  ASSERT_EQ(placed.vertices.size(), loaded.vertices.size());
  for (std::size_t i = 0; i < placed.vertices.size(); ++i) EXPECT_EQ(placed.vertices[i], loaded.vertices[i]);
}

// A binary STL stores floats: 2^-24 relative; the same vertices moved off the float grid: 2^-53.
TEST(Placement, CoordinatePrecisionOfTheFile) {
  const fg::TriangleMesh file = fg::load_mesh(std::string(FG_SOURCE_DIR) + "/testdata/rotor37_blade.stl");
  const fg::CoordinatePrecision c = fg::coordinate_precision(file, 1.0);
  EXPECT_TRUE(c.float32);
  EXPECT_EQ(c.unit_roundoff, std::ldexp(1.0, -24));
  double m = 0.0;
  for (const auto& v : file.vertices) m = std::max(m, v.norm());
  EXPECT_EQ(c.max_norm, m);
  EXPECT_GE(c.bound, m * std::ldexp(1.0, -24));
  EXPECT_LE(c.bound, m * std::ldexp(1.0, -24) * (1 + 1e-6));
  EXPECT_DOUBLE_EQ(fg::coordinate_precision(file, 0.001).bound, 0.001 * c.bound);
  fg::TriangleMesh moved = file;
  for (auto& v : moved.vertices) v *= 1.0 + 1e-12;
  EXPECT_FALSE(fg::coordinate_precision(moved, 1.0).float32);
  // Oracle: every float rounding of a double moves it by at most the bound.
  for (const auto& v : moved.vertices) {
    const Eigen::Vector3d f(double(float(v.x())), double(float(v.y())), double(float(v.z())));
    EXPECT_LE((f - v).norm(),
              fg::coordinate_precision(moved, 1.0).max_norm * std::ldexp(1.0, -24) * (1 + 1e-6));
  }
}

}  // namespace

#include "formats/mesh_source.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <random>

#include "formats/error.hpp"

namespace {

fg::Placement random_placement(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  fg::Placement p;
  p.scale = std::exp(3.0 * u(rng));
  const Eigen::Quaterniond q(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized());
  p.transform.topLeftCorner<3, 3>() = q.toRotationMatrix();
  p.transform.topRightCorner<3, 1>() = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return p;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const fg::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(MeshSource, CommentRoundTripsBitForBit) {
  std::mt19937_64 rng(7);
  for (int i = 0; i < 200; ++i) {
    fg::MeshSource s;
    s.mesh = i % 2 ? "dir with space/blade.stl" : "<stdin>";
    if (i % 3) s.sha256 = std::string(64, "0123456789abcdef"[i % 16]);
    s.placement = random_placement(rng);
    const std::optional<fg::MeshSource> r =
        fg::read_source_comment({"other", fg::source_comment(s)}, "c.ply");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->mesh, s.mesh);
    EXPECT_EQ(r->sha256, s.sha256);
    EXPECT_EQ(r->placement.scale, s.placement.scale);
    EXPECT_EQ(r->placement.transform, s.placement.transform);
    const std::optional<fg::MeshSource> j =
        fg::read_source_json(nlohmann::json{{"source", fg::source_json(s)}}, "e.json");
    ASSERT_TRUE(j);
    EXPECT_EQ(j->placement.transform, s.placement.transform);
    EXPECT_EQ(j->sha256, s.sha256);
  }
}

TEST(MeshSource, AbsentIsNone) {
  EXPECT_FALSE(fg::read_source_comment({"fghocbf input triangles 4"}, "c.ply"));
  EXPECT_FALSE(fg::read_source_json(nlohmann::json::object(), "e.json"));
}

TEST(MeshSource, MalformedIsAnError) {
  EXPECT_NE(
      error_of([] { fg::read_source_comment({"fghocbf source scale x"}, "c.ply"); }).find("c.ply: comment"),
      std::string::npos);
  EXPECT_NE(error_of([] {
              fg::read_source_comment({"fghocbf source scale 1 transform 1 0 0"}, "c.ply");
            }).find("transform: expected 12 numbers"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              fg::read_source_comment({"fghocbf source scale 1 transform 2 0 0 0 0 2 0 0 0 0 2 0 mesh m"},
                                      "c.ply");
            }).find("not rigid"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              fg::read_source_json({{"source", {{"mesh", "m"}, {"scale", 1}}}}, "e.json");
            }).find("e.json: source.transform"),
            std::string::npos);
}

TEST(Placement, TransformFromNumbers) {
  const std::vector<double> twelve = {0, -1, 0, 0.5, 1, 0, 0, 0, 0, 0, 1, 0.3};
  const Eigen::Matrix4d t = fg::transform_from_numbers(twelve, "--transform");
  EXPECT_EQ(t(0, 1), -1.0);
  EXPECT_EQ(t(2, 3), 0.3);
  EXPECT_EQ(t.row(3), Eigen::RowVector4d(0, 0, 0, 1));
  std::vector<double> sixteen = twelve;
  sixteen.insert(sixteen.end(), {0, 0, 0, 1});
  EXPECT_EQ(fg::transform_from_numbers(sixteen, "--transform"), t);
  EXPECT_EQ(error_of([] {
              fg::transform_from_numbers({1, 2, 3}, "--transform");
            }),
            "--transform: expected 12 or 16 numbers (row-major 3 x 4 or 4 x 4), got 3");
  EXPECT_NE(error_of([] {
              fg::transform_from_numbers({2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0}, "--transform");
            }).find("--transform: not rigid: rotation part not orthonormal"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              fg::transform_from_numbers({-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}, "--transform");
            }).find("reflection"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              fg::transform_from_numbers({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 1, 1}, "--transform");
            }).find("last row must be 0 0 0 1"),
            std::string::npos);
}

TEST(Placement, SameWithinTolerance) {
  fg::Placement a, b;
  b.transform(0, 3) = 1e-12;
  EXPECT_TRUE(fg::same_placement(a, b));
  b.transform(0, 3) = 1e-6;
  EXPECT_FALSE(fg::same_placement(a, b));
  b = a;
  b.scale = 0.001;
  EXPECT_FALSE(fg::same_placement(a, b));
}

}  // namespace

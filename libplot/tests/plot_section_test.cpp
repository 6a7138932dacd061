// plot_section.hpp: the plane's axes, the mesh section against a hand-computed one, the
// shaft-to-mesh gap against the known distance, and a plane that misses the mesh refused.
#include "plot/plot_section.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "formats/error.hpp"

namespace fg {
namespace {

// A square plate x = x0, y and z in [-0.05, 0.05] (two triangles).
TriangleMesh plate_at(double x0, double z_shift = 0.0) {
  TriangleMesh m;
  m.vertices = {{x0, -0.05, -0.05 + z_shift},
                {x0, 0.05, -0.05 + z_shift},
                {x0, 0.05, 0.05 + z_shift},
                {x0, -0.05, 0.05 + z_shift}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

TEST(SectionPlane, OrthonormalAndSeenAlongTheNormal) {
  for (const Eigen::Vector3d& n :
       {Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(0, 1, 0)}) {
    const SectionPlane pl = section_plane(Eigen::Vector3d(0.1, 0.2, 0.3), n);
    EXPECT_NEAR(pl.u_axis.norm(), 1.0, 1e-12);
    EXPECT_NEAR(pl.v_axis.norm(), 1.0, 1e-12);
    EXPECT_NEAR(pl.u_axis.dot(pl.normal), 0.0, 1e-12);
    EXPECT_NEAR(pl.v_axis.dot(pl.normal), 0.0, 1e-12);
    EXPECT_NEAR((pl.u_axis.cross(pl.v_axis) + pl.normal).norm(), 0.0, 1e-12);
  }
  EXPECT_THROW(section_plane(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()), std::invalid_argument);
}

TEST(MeshSection, TetrahedronCutHalfway) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  const auto segs = mesh_section(m, section_plane(Eigen::Vector3d(0, 0, 0.5), Eigen::Vector3d::UnitZ()));
  ASSERT_EQ(segs.size(), 3u);  // the three side faces; the bottom lies below
  double length = 0;
  for (const auto& [a, b] : segs) {
    EXPECT_NEAR(a.z(), 0.5, 1e-15);
    EXPECT_NEAR(b.z(), 0.5, 1e-15);
    length += (a - b).norm();
  }
  EXPECT_NEAR(length, 0.5 + 0.5 + std::sqrt(0.5), 1e-12);  // the triangle (0,0) (0.5,0) (0,0.5)
}

TEST(PlotSection, ShaftToMeshIsTheKnownGap) {
  const Capsule shaft{"tool", {0, 0, 0.1}, {0, 0, 0}, 0.004};
  const SectionPlane pl = section_plane(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -1));
  SuperEllipsoid se;
  se.center = Eigen::Vector3d(0.025, 0, 0);
  se.semi_axes = Eigen::Vector3d(0.004, 0.06, 0.06);
  const SectionFigure fig = plot_section(plate_at(0.025), {se}, pl, shaft);
  EXPECT_NEAR(fig.shaft_to_mesh, 0.021, 1e-12);
  // The envelope's face at x = 0.021: its boundary pixels within a pixel (60 mm / 800) of it.
  EXPECT_NEAR(fig.shaft_to_envelope, 0.017, 0.06 / 800);
  EXPECT_GE(fig.mesh_segments, 1u);
  const PanelMap& p = fig.panel("section");
  EXPECT_EQ(
      fig.image.at(p.pixel(Eigen::Vector3d(0.002, 0, 0)).x(), p.pixel(Eigen::Vector3d(0.002, 0, 0)).y()),
      kShaftColor);
  const Eigen::Vector2i m = p.pixel(Eigen::Vector3d(0.025, 0.01, 0));
  bool mesh_near = false;
  for (int dc = -1; dc <= 1; ++dc)
    mesh_near = mesh_near || fig.image.at(m.x() + dc, m.y()) == kMeshSectionColor;
  EXPECT_TRUE(mesh_near);
}

TEST(PlotSection, RefusesAPlaneThatMissesTheMesh) {
  const Capsule shaft{"tool", {0, 0, 0.1}, {0, 0, 0}, 0.004};
  const SectionPlane pl = section_plane(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -1));
  EXPECT_THROW(plot_section(plate_at(0.025, 0.2), {}, pl, shaft), InputError);  // above the plane
  PlotSectionOptions small;
  small.half_width = 0.01;
  EXPECT_THROW(plot_section(plate_at(0.025), {}, pl, shaft, small), InputError);  // outside the square
}

}  // namespace
}  // namespace fg

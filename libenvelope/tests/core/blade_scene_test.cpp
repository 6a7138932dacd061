#include "envelope/core/blade_scene.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "envelope/core/mesh.hpp"

namespace {

// Area of the cross-section of a closed outward mesh with the plane z = z0: every straddling
// triangle contributes one segment, directed so that the outside is on its right; the section
// area is then (1/2) sum (P x Q)_z (shoelace on unordered, oriented segments).
double slice_area(const fg::TriangleMesh& m, double z0) {
  double area = 0.0;
  for (std::size_t t = 0; t < m.num_triangles(); ++t) {
    Eigen::Vector3d p[3];
    double d[3];
    for (int k = 0; k < 3; ++k) {
      p[k] = m.vertices[m.triangles[t][k]];
      d[k] = p[k].z() - z0;
    }
    Eigen::Vector3d cut[2];
    int nc = 0;
    for (int k = 0; k < 3; ++k) {
      const int j = (k + 1) % 3;
      if ((d[k] < 0) != (d[j] < 0)) {
        const double s = d[k] / (d[k] - d[j]);
        if (nc < 2) cut[nc++] = p[k] + s * (p[j] - p[k]);
      }
    }
    if (nc != 2) continue;
    const Eigen::Vector3d n = (p[1] - p[0]).cross(p[2] - p[0]);
    const Eigen::Vector3d dir = Eigen::Vector3d::UnitZ().cross(n);
    Eigen::Vector3d a = cut[0], b = cut[1];
    if ((b - a).dot(dir) < 0) std::swap(a, b);
    area += 0.5 * (a.x() * b.y() - a.y() * b.x());
  }
  return area;
}

// Volume by integrating slice areas along z (midpoint rule at slice heights that avoid the
// mesh's section stations).
double integrated_volume(const fg::TriangleMesh& m, double z_lo, double z_hi, int slices = 211) {
  double v = 0.0;
  const double dz = (z_hi - z_lo) / slices;
  for (int j = 0; j < slices; ++j) v += slice_area(m, z_lo + (j + 0.5) * dz) * dz;
  return v;
}

// Closed-form NACA section area: integral of twice the thickness polynomial, chord 1.
double naca_area(double t) {
  return 10.0 * t * (0.2969 * 2.0 / 3.0 - 0.1260 / 2.0 - 0.3516 / 3.0 + 0.2843 / 4.0 - 0.1036 / 5.0);
}

double shoelace(const std::vector<Eigen::Vector2d>& poly) {
  double a = 0.0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const auto& p = poly[i];
    const auto& q = poly[(i + 1) % poly.size()];
    a += p.x() * q.y() - p.y() * q.x();
  }
  return 0.5 * a;
}

TEST(BladeScene, SectionAreaMatchesClosedForm) {
  for (double t : {0.04, 0.1, 0.2}) {
    const auto ring = fg::naca4_section(0.0, 0.0, t, 400);
    EXPECT_EQ(ring.size(), 800u);
    EXPECT_NEAR(shoelace(ring), naca_area(t), 2e-3 * naca_area(t)) << t;
  }
  // Camber moves the section but (to first order) keeps its area; counter-clockwise.
  const auto cambered = fg::naca4_section(0.04, 0.4, 0.12, 400);
  EXPECT_NEAR(shoelace(cambered), naca_area(0.12), 0.01 * naca_area(0.12));
}

struct Case {
  const char* name;
  fg::BladeSceneOptions opt;
};

std::vector<Case> cases() {
  std::vector<Case> c;
  c.push_back({"default", {}});
  fg::BladeSceneOptions tw;
  tw.blade.twist_hub = 0.3;
  tw.blade.twist_tip = -0.5;
  tw.blade.chord_tip = 0.06;
  tw.blade.lean = 0.2;
  tw.blade.sweep = -0.1;
  tw.blade.camber = 0.05;
  c.push_back({"twisted-tapered-leaning", tw});
  fg::BladeSceneOptions cas;
  cas.count = 3;
  cas.gaps = {0.2, 0.1};
  cas.blade.camber = 0.02;
  cas.blade.thickness = 0.06;
  c.push_back({"cascade", cas});
  return c;
}

TEST(BladeScene, ClosedOrientedAndVolumeMatchesSectionIntegral) {
  for (const auto& [name, opt] : cases()) {
    const fg::TriangleMesh m = fg::make_blade_scene(opt);
    const fg::MeshTopology t = fg::mesh_topology(m);
    EXPECT_TRUE(t.closed()) << name;
    EXPECT_TRUE(t.oriented()) << name;
    EXPECT_EQ(t.components, static_cast<std::size_t>(opt.count)) << name;
    fg::TriangleMesh copy = m;
    EXPECT_EQ(fg::orient_outward(copy), 0u) << name;  // already outward
    const double z0 = opt.position.z(), z1 = z0 + opt.blade.span;
    const double vol = fg::signed_volume(m);
    const double integ = integrated_volume(m, z0, z1);
    EXPECT_GT(vol, 0.0) << name;
    EXPECT_NEAR(vol, integ, 0.005 * integ) << name;
    // And against the closed form for constant-chord blades (twist only rotates sections).
    if (opt.blade.chord_tip == 0.0) {
      const double c = opt.blade.chord;
      const double closed = opt.count * naca_area(opt.blade.thickness) * c * c * opt.blade.span;
      EXPECT_NEAR(vol, closed, 0.005 * closed) << name;
    }
  }
}

TEST(BladeScene, PlacementIsRigid) {
  fg::BladeSceneOptions a;
  a.count = 2;
  a.pitch = 0.05;
  fg::BladeSceneOptions b = a;
  b.position = {0.3, -0.2, 0.6};
  b.rpy = {0.3, -0.4, 1.1};
  const fg::TriangleMesh ma = fg::make_blade_scene(a), mb = fg::make_blade_scene(b);
  EXPECT_NEAR(fg::signed_volume(ma), fg::signed_volume(mb), 1e-12);
  EXPECT_NEAR(ma.total_area(), mb.total_area(), 1e-12);
  EXPECT_TRUE(fg::mesh_topology(mb).oriented());
  // Default frame: chord along x, cascade along y, span along z from the position.
  Eigen::Vector3d lo = ma.vertices[0], hi = ma.vertices[0];
  for (const auto& v : ma.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  EXPECT_NEAR(hi.x() - lo.x(), a.blade.chord, 1e-9);
  EXPECT_NEAR(lo.z(), a.position.z(), 1e-12);
  EXPECT_NEAR(hi.z(), a.position.z() + a.blade.span, 1e-12);
  EXPECT_GT(hi.y() - lo.y(), a.pitch);
}

TEST(BladeScene, RejectsBadOptions) {
  auto bad = [](auto edit) {
    fg::BladeSceneOptions o;
    edit(o);
    EXPECT_THROW(fg::make_blade_scene(o), std::invalid_argument);
  };
  bad([](auto& o) { o.blade.chord = 0; });
  bad([](auto& o) { o.blade.span = -1; });
  bad([](auto& o) { o.blade.thickness = 0; });
  bad([](auto& o) { o.blade.camber = 0.02; o.blade.camber_pos = 0; });
  bad([](auto& o) { o.blade.chord_points = 2; });
  bad([](auto& o) { o.count = 0; });
  bad([](auto& o) { o.count = 3; o.gaps = {0.2}; });
  bad([](auto& o) { o.count = 2; o.pitch = 0.001; });  // overlapping blades
  bad([](auto& o) { o.position.x() = std::nan(""); });
}

}  // namespace

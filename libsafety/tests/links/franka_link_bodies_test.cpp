// The guarded bodies of franka_body_capsules enclose the real Franka links: on each link mesh of
// testdata/franka/meshes (franka_description's visual meshes, links 1-7, the flange in link 7),
// every vertex and every triangle lies inside the capsules of its frame. Exact, not sampled: a
// vertex is inside when its distance to a capsule's segment is <= the radius (double
// arithmetic, no tolerance); a triangle is inside when one capsule holds its three corners
// (capsules are convex). Printed per link: the bodies' union volume (1 mm grid), the mesh's
// convex hull volume and the fraction added. Also: the meshes are in the frames franka_frames
// computes (their bounding boxes against Franka's collision hulls; franka_frames against the
// URDF joint origins of franka_arm.xacro; the placed meshes of consecutive links touch). And
// the links' solid, sampled on a grid, is inside the bodies too.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <unordered_map>

#include "link_mesh.hpp"
#include "safety/body_capsules_at.hpp"
#include "safety/franka_bodies.hpp"
#include "safety/franka_model.hpp"

namespace {

const std::string kMeshes = std::string(FG_SOURCE_DIR) + "/testdata/franka/meshes";

double dist(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double t = d.squaredNorm() > 0 ? std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

struct Cap {
  Eigen::Vector3d a, b;
  double r;
};

std::vector<Cap> caps_of_frame(int frame, double shrink = 0.0) {
  std::vector<Cap> out;
  for (const fg::BodyCapsule& c : fg::franka_body_capsules(0.1, 0.004))
    if (c.frame == frame) out.push_back({c.a, c.b, c.radius - shrink});
  return out;
}

struct Certificate {
  int vertices_outside = 0, triangles_outside = 0;
  double worst_margin = std::numeric_limits<double>::infinity();  // m: min over vertices of max (r - d)
};

Certificate certify(const fg::LinkMesh& m, const std::vector<Cap>& caps) {
  Certificate c;
  std::vector<std::vector<char>> in(caps.size(), std::vector<char>(m.vertices.size(), 0));
  for (std::size_t v = 0; v < m.vertices.size(); ++v) {
    double best = -std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < caps.size(); ++k) {
      const double d = dist(m.vertices[v], caps[k].a, caps[k].b);
      in[k][v] = d <= caps[k].r;
      best = std::max(best, caps[k].r - d);
    }
    if (best < 0) ++c.vertices_outside;
    c.worst_margin = std::min(c.worst_margin, best);
  }
  for (const auto& t : m.triangles) {
    bool held = false;
    for (std::size_t k = 0; k < caps.size() && !held; ++k) held = in[k][t[0]] && in[k][t[1]] && in[k][t[2]];
    if (!held) ++c.triangles_outside;
  }
  return c;
}

double union_volume(const std::vector<Cap>& caps, double h) {  // midpoint rule on a grid
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (const Cap& c : caps) {
    lo = lo.cwiseMin(c.a.cwiseMin(c.b) - Eigen::Vector3d::Constant(c.r));
    hi = hi.cwiseMax(c.a.cwiseMax(c.b) + Eigen::Vector3d::Constant(c.r));
  }
  long inside = 0;
  for (double x = lo.x() + h / 2; x < hi.x(); x += h)
    for (double y = lo.y() + h / 2; y < hi.y(); y += h)
      for (double z = lo.z() + h / 2; z < hi.z(); z += h)
        for (const Cap& c : caps)
          if (dist({x, y, z}, c.a, c.b) <= c.r) {
            ++inside;
            break;
          }
  return inside * h * h * h;
}

std::string visual(int link) { return kMeshes + "/visual/link" + std::to_string(link) + ".dae"; }

TEST(FrankaLinkBodies, EveryVertexAndTriangleOfEveryLinkInside) {
  std::printf("link  vertices triangles bodies  margin_mm  bodies_cm3  hull_cm3  added\n");
  double total_bodies = 0.0, total_hull = 0.0;
  for (int link = 1; link <= 7; ++link) {
    const fg::LinkMesh m = fg::read_link_mesh(visual(link));
    const std::vector<Cap> caps = caps_of_frame(link);
    ASSERT_GE(caps.size(), 1u) << "link " << link << " has no guarded body";
    const Certificate c = certify(m, caps);
    EXPECT_EQ(c.vertices_outside, 0) << "link " << link;
    EXPECT_EQ(c.triangles_outside, 0) << "link " << link;
    const double bodies = union_volume(caps, 1e-3), hull = fg::convex_hull_volume(m.vertices);
    total_bodies += bodies;
    total_hull += hull;
    std::printf("%4d %9zu %9zu %6zu %10.2f %11.1f %9.1f %6.3f\n", link, m.vertices.size(), m.triangles.size(),
                caps.size(), c.worst_margin * 1e3, bodies * 1e6, hull * 1e6, bodies / hull - 1.0);
    // Not vacuous: 1 mm thinner bodies leave vertices out (the fit is tight).
    EXPECT_GT(certify(m, caps_of_frame(link, 1e-3)).vertices_outside, 0) << "link " << link;
  }
  std::printf("all  %44.1f %9.1f %6.3f\n", total_bodies * 1e6, total_hull * 1e6, total_bodies / total_hull - 1.0);
}

TEST(FrankaLinkBodies, MeshesMatchTheCollisionHullsBoundingBoxes) {
  for (int link = 1; link <= 7; ++link) {
    const fg::LinkMesh vis = fg::read_link_mesh(visual(link));
    const fg::LinkMesh col = fg::read_link_mesh(kMeshes + "/collision/link" + std::to_string(link) + ".obj");
    Eigen::Vector3d vlo = Eigen::Vector3d::Constant(1e9), vhi = -vlo, clo = vlo, chi = vhi;
    for (const auto& p : vis.vertices) vlo = vlo.cwiseMin(p), vhi = vhi.cwiseMax(p);
    for (const auto& p : col.vertices) clo = clo.cwiseMin(p), chi = chi.cwiseMax(p);
    for (int i = 0; i < 3; ++i) {
      // Link 5's hull reaches 5.6 mm below its visual mesh; elsewhere they agree to 0.5 mm.
      const double tol_lo = (link == 5 && i == 2) ? 6e-3 : 5e-4;
      EXPECT_NEAR(vlo[i], clo[i], tol_lo) << "link " << link << " axis " << i;
      EXPECT_NEAR(vhi[i], chi[i], 5e-4) << "link " << link << " axis " << i;
    }
  }
}

// The solid, sampled: cell centres of a 2 mm grid that the mesh surrounds along all three axes
// (a crossing of the mesh on both sides of the point along x, along y and along z: every point
// inside a closed surface is so, and some pocket points too) are inside the bodies. A covered
// surface alone would not exclude a body with a hole inside the link.
std::vector<Eigen::Vector3d> surrounded_points(const fg::LinkMesh& m, double h) {
  Eigen::Vector3d lo = m.vertices[0], hi = lo;
  for (const auto& v : m.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  const Eigen::Vector3i n = ((hi - lo) / h).array().ceil().cast<int>();
  auto col = [](long i, long j) { return i * 1000003L + j; };
  std::array<std::unordered_map<long, std::vector<double>>, 3> hits;  // axis -> column -> crossings
  for (const auto& t : m.triangles)
    for (int ax = 0; ax < 3; ++ax) {
      const int u = (ax + 1) % 3, w = (ax + 2) % 3;
      const Eigen::Vector3d &A = m.vertices[t[0]], &B = m.vertices[t[1]], &C = m.vertices[t[2]];
      const double det = (B[u] - A[u]) * (C[w] - A[w]) - (C[u] - A[u]) * (B[w] - A[w]);
      if (det == 0.0) continue;  // edge-on along ax
      const int i0 = static_cast<int>(std::ceil((std::min({A[u], B[u], C[u]}) - lo[u]) / h - 0.5));
      const int j0 = static_cast<int>(std::ceil((std::min({A[w], B[w], C[w]}) - lo[w]) / h - 0.5));
      for (int i = i0; lo[u] + (i + 0.5) * h <= std::max({A[u], B[u], C[u]}); ++i)
        for (int j = j0; lo[w] + (j + 0.5) * h <= std::max({A[w], B[w], C[w]}); ++j) {
          const double pu = lo[u] + (i + 0.5) * h, pw = lo[w] + (j + 0.5) * h;
          const double l1 = ((pu - A[u]) * (C[w] - A[w]) - (C[u] - A[u]) * (pw - A[w])) / det;
          const double l2 = ((B[u] - A[u]) * (pw - A[w]) - (pu - A[u]) * (B[w] - A[w])) / det;
          if (l1 < 0 || l2 < 0 || l1 + l2 > 1) continue;
          hits[ax][col(i, j)].push_back(A[ax] + l1 * (B[ax] - A[ax]) + l2 * (C[ax] - A[ax]));
        }
    }
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < n.x(); ++i)
    for (int j = 0; j < n.y(); ++j)
      for (int k = 0; k < n.z(); ++k) {
        const Eigen::Vector3d p = lo + h * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5);
        const int idx[3] = {i, j, k};
        bool surrounded = true;
        for (int ax = 0; ax < 3 && surrounded; ++ax) {
          const auto it = hits[ax].find(col(idx[(ax + 1) % 3], idx[(ax + 2) % 3]));
          if (it == hits[ax].end()) {
            surrounded = false;
            break;
          }
          bool below = false, above = false;
          for (double x : it->second) (x < p[ax] ? below : above) = true;
          surrounded = below && above;
        }
        if (surrounded) out.push_back(p);
      }
  return out;
}

TEST(FrankaLinkBodies, SolidSampledInsideTheBodies) {
  for (int link = 1; link <= 7; ++link) {
    const fg::LinkMesh m = fg::read_link_mesh(visual(link));
    const std::vector<Cap> caps = caps_of_frame(link);
    const auto pts = surrounded_points(m, 2e-3);
    int outside = 0;
    for (const auto& p : pts) {
      bool in = false;
      for (const Cap& c : caps) in = in || dist(p, c.a, c.b) <= c.r;
      outside += !in;
    }
    std::printf("link %d: %zu grid points surrounded by the mesh (%.0f cm^3), %d outside the bodies\n", link,
                pts.size(), pts.size() * 8e-9 * 1e6, outside);
    EXPECT_GT(pts.size(), 1000u) << "link " << link;
    EXPECT_EQ(outside, 0) << "link " << link;
  }
}

// franka_arm.xacro's joint origins (rpy, xyz) of joints 1..8 (8 = the fixed flange joint):
// panda_link<i> = panda_link<i-1> * Trans(xyz) * RPY(rpy) * RotZ(q_i).
Eigen::Isometry3d urdf_joint(int j, double q) {
  static const double h = M_PI / 2;
  static const double rpy_x[8] = {0, -h, h, h, -h, h, h, 0};
  static const Eigen::Vector3d xyz[8] = {{0, 0, 0.333}, {0, 0, 0},     {0, -0.316, 0}, {0.0825, 0, 0},
                                         {-0.0825, 0.384, 0}, {0, 0, 0}, {0.088, 0, 0},  {0, 0, 0.107}};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(xyz[j - 1]);
  T.rotate(Eigen::AngleAxisd(rpy_x[j - 1], Eigen::Vector3d::UnitX()));
  T.rotate(Eigen::AngleAxisd(q, Eigen::Vector3d::UnitZ()));
  return T;
}

TEST(FrankaLinkBodies, FramesAreTheUrdfLinkFrames) {
  const fg::FrankaModel model = fg::make_franka_model();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  double worst = 0.0;
  for (int t = 0; t < 20; ++t) {
    fg::Vector7d q = model.q_ready;
    if (t > 0)
      for (int i = 0; i < 7; ++i) q[i] = model.q_min[i] + U(rng) * (model.q_max[i] - model.q_min[i]);
    fg::FrankaFrames fr;
    fg::franka_frames(model, q, fr);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int j = 1; j <= 8; ++j) {
      T = T * urdf_joint(j, j <= 7 ? q[j - 1] : 0.0);
      worst = std::max(worst, (T.translation() - fr.o[j]).norm());
      worst = std::max(worst, (T.linear() - fr.R[j]).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LT(worst, 1e-12);
}

// The smallest distance (m) between two point sets, by a 5 mm bucket grid (exact for distances
// below 5 mm, else returns 5 mm).
double gap(const std::vector<Eigen::Vector3d>& A, const std::vector<Eigen::Vector3d>& B) {
  const double h = 5e-3;
  auto key = [&](const Eigen::Vector3d& p, int dx, int dy, int dz) {
    const long x = static_cast<long>(std::floor(p.x() / h)) + dx, y = static_cast<long>(std::floor(p.y() / h)) + dy,
               z = static_cast<long>(std::floor(p.z() / h)) + dz;
    return (x * 73856093) ^ (y * 19349663) ^ (z * 83492791);
  };
  std::unordered_multimap<long, int> grid;
  for (std::size_t i = 0; i < A.size(); ++i) grid.emplace(key(A[i], 0, 0, 0), static_cast<int>(i));
  double best = h;
  for (const auto& p : B)
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto [lo, hi] = grid.equal_range(key(p, dx, dy, dz));
          for (auto it = lo; it != hi; ++it) best = std::min(best, (A[it->second] - p).norm());
        }
  return best;
}

TEST(FrankaLinkBodies, PlacedMeshesFormTheArmInsideTheirCapsules) {
  // At the ready pose: each link's mesh placed by franka_frames lies in its frame's capsules
  // placed by body_capsules_at, and touches the next link's mesh (a wrong frame would open a gap).
  const fg::FrankaModel model = fg::make_franka_model();
  fg::FrankaFrames fr;
  fg::franka_frames(model, model.q_ready, fr);
  const auto caps = fg::franka_body_capsules(0.1, 0.004);
  const auto world = fg::body_capsules_at(fr, caps);
  std::vector<std::vector<Eigen::Vector3d>> placed(8);
  for (int link = 1; link <= 7; ++link) {
    const fg::LinkMesh m = fg::read_link_mesh(visual(link));
    int outside = 0;
    for (const auto& v : m.vertices) {
      const Eigen::Vector3d p = fr.point(link, v);
      placed[link].push_back(p);
      bool in = false;
      for (std::size_t c = 0; c < caps.size() && !in; ++c)
        in = caps[c].frame == link && dist(p, world[c].a, world[c].b) <= world[c].radius + 1e-12;
      outside += !in;
    }
    EXPECT_EQ(outside, 0) << "link " << link;
  }
  for (int link = 1; link < 7; ++link) {
    const double g = gap(placed[link], placed[link + 1]);
    std::printf("gap link %d - link %d at the ready pose: %.2f mm\n", link, link + 1, g * 1e3);
    EXPECT_LT(g, 2e-3) << "links " << link << " and " << link + 1;
  }
}

}  // namespace

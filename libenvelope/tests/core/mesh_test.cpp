#include "envelope/mesh.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "formats/error.hpp"
#include "formats/io.hpp"

namespace {

std::string data(const std::string& rel) { return std::string(FG_SOURCE_DIR) + "/testdata/" + rel; }

std::string tmpdir() {
  const auto d = std::filesystem::temp_directory_path() / ("fg_mesh_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d.string();
}

// Axis-aligned box [lo, hi], outward winding, 12 triangles on 8 shared vertices.
fg::TriangleMesh box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  fg::TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
  const int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : q) {
    m.triangles.emplace_back(f[0], f[1], f[2]);
    m.triangles.emplace_back(f[0], f[2], f[3]);
  }
  return m;
}

std::string ascii_stl(const fg::TriangleMesh& m) {
  std::ostringstream s;
  s.precision(17);
  s << "solid test\n";
  for (std::size_t t = 0; t < m.num_triangles(); ++t) {
    s << "facet normal 0 0 0\nouter loop\n";
    for (int k = 0; k < 3; ++k) {
      const auto& v = m.vertices[m.triangles[t][k]];
      s << "vertex " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
    }
    s << "endloop\nendfacet\n";
  }
  s << "endsolid test\n";
  return s.str();
}

TEST(Mesh, BoxTopologyAndVolume) {
  const fg::TriangleMesh m = box({10, 20, 30}, {12, 21, 30.5});
  const fg::MeshTopology t = fg::mesh_topology(m);
  EXPECT_TRUE(t.closed());
  EXPECT_TRUE(t.oriented());
  EXPECT_EQ(t.components, 1u);
  EXPECT_NEAR(fg::signed_volume(m), 2.0 * 1.0 * 0.5, 1e-12);
  EXPECT_NEAR(m.total_area(), 2 * (2 * 1 + 2 * 0.5 + 1 * 0.5), 1e-12);
  // Face normal of the bottom face (z = lo) points down.
  EXPECT_NEAR(m.normal(0).z(), -1.0, 1e-15);
}

TEST(Mesh, TetrahedronVolumeMatchesDeterminant) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 100; ++trial) {
    fg::TriangleMesh m;
    for (int i = 0; i < 4; ++i) m.vertices.emplace_back(g(rng), g(rng), g(rng));
    m.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
    Eigen::Matrix3d d;
    d << m.vertices[1] - m.vertices[0], m.vertices[2] - m.vertices[0], m.vertices[3] - m.vertices[0];
    const double det6 = d.determinant() / 6.0;  // positive when 0,1,2,3 is right-handed
    EXPECT_NEAR(fg::signed_volume(m), det6, 1e-12 + 1e-12 * std::abs(det6))
        << trial;
  }
}

TEST(Mesh, OpenMeshHasBoundary) {
  fg::TriangleMesh m = box({0, 0, 0}, {1, 1, 1});
  m.triangles.pop_back();
  const auto t = fg::mesh_topology(m);
  EXPECT_EQ(t.boundary_edges, 3u);
  EXPECT_FALSE(t.closed());
}

TEST(Mesh, InconsistentEdgesCounted) {
  fg::TriangleMesh m = box({0, 0, 0}, {1, 1, 1});
  std::swap(m.triangles[3][1], m.triangles[3][2]);
  const auto t = fg::mesh_topology(m);
  EXPECT_TRUE(t.closed());
  EXPECT_FALSE(t.oriented());
  EXPECT_EQ(t.inconsistent_edges, 3u);
}

TEST(Mesh, TwoComponents) {
  fg::TriangleMesh a = box({0, 0, 0}, {1, 1, 1});
  const fg::TriangleMesh b = box({3, 0, 0}, {4, 2, 1});
  const int off = static_cast<int>(a.vertices.size());
  for (const auto& v : b.vertices) a.vertices.push_back(v);
  for (const auto& t : b.triangles) a.triangles.push_back(t + Eigen::Vector3i::Constant(off));
  const auto t = fg::mesh_topology(a);
  EXPECT_EQ(t.components, 2u);
  EXPECT_NEAR(fg::signed_volume(a), 3.0, 1e-12);
}

TEST(Mesh, OrientOutwardRepairsRandomFlips) {
  std::mt19937_64 rng(3);
  const fg::TriangleMesh ref = box({-1, 2, 5}, {0.5, 2.25, 7});
  for (int trial = 0; trial < 200; ++trial) {
    fg::TriangleMesh m = ref;
    std::size_t flipped = 0;
    for (auto& t : m.triangles)
      if (rng() & 1) {
        std::swap(t[1], t[2]);
        ++flipped;
      }
    const std::size_t n = fg::orient_outward(m);
    EXPECT_EQ(n, flipped) << trial;
    EXPECT_TRUE(fg::mesh_topology(m).oriented());
    for (std::size_t t = 0; t < m.num_triangles(); ++t)
      EXPECT_NEAR((m.normal(t) - ref.normal(t)).norm(), 0.0, 1e-15);
  }
}

TEST(Mesh, OrientOutwardLeavesOpenMeshes) {
  fg::TriangleMesh m = box({0, 0, 0}, {1, 1, 1});
  m.triangles.pop_back();
  for (auto& t : m.triangles) std::swap(t[1], t[2]);
  const fg::TriangleMesh before = m;
  EXPECT_EQ(fg::orient_outward(m), 0u);
  EXPECT_EQ(m.triangles, before.triangles);
}

TEST(Mesh, LoadAsciiStlMergesVerticesAndAppliesScaleAndTransform) {
  const fg::TriangleMesh ref = box({0, 0, 0}, {1000, 500, 250});
  const std::string stl = ascii_stl(ref);
  fg::MeshLoadOptions opt;
  opt.scale = 0.001;
  opt.transform(0, 3) = 1.0;  // translate +1 m in x after scaling
  const fg::TriangleMesh m = fg::load_mesh_from_memory(stl, "box.stl", opt);
  EXPECT_EQ(m.num_vertices(), 8u);
  EXPECT_EQ(m.num_triangles(), 12u);
  EXPECT_TRUE(fg::mesh_topology(m).oriented());
  EXPECT_NEAR(fg::signed_volume(m), 1.0 * 0.5 * 0.25, 1e-9);
  for (const auto& v : m.vertices) EXPECT_GE(v.x(), 1.0 - 1e-12);
}

TEST(Mesh, SniffsObjOffPlyFromMemory) {
  const fg::TriangleMesh ref = box({0, 0, 0}, {1, 2, 3});
  std::ostringstream obj, off, ply;
  for (const auto& v : ref.vertices) obj << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  for (const auto& t : ref.triangles) obj << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
  off << "OFF\n8 12 0\n";
  for (const auto& v : ref.vertices) off << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  for (const auto& t : ref.triangles) off << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
  ply << "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
         "element face 12\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& v : ref.vertices) ply << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  for (const auto& t : ref.triangles) ply << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
  for (const std::string& s : {obj.str(), off.str(), ply.str()}) {
    const fg::TriangleMesh m = fg::load_mesh_from_memory(s, "<stdin>");
    EXPECT_EQ(m.num_triangles(), 12u) << s.substr(0, 3);
    EXPECT_TRUE(fg::mesh_topology(m).oriented()) << s.substr(0, 3);
    EXPECT_NEAR(fg::signed_volume(m), 6.0, 1e-6) << s.substr(0, 3);
  }
}

TEST(Mesh, SaveLoadRoundTripEveryFormat) {
  const fg::TriangleMesh ref = box({0.25, -0.5, 0.125}, {0.75, 0.5, 1.0});
  const std::string dir = tmpdir();
  for (const std::string ext : {"stl", "obj", "ply", "glb"}) {
    const std::string path = dir + "/box." + ext;
    fg::save_mesh(ref, path);
    const fg::TriangleMesh m = fg::load_mesh(path);
    EXPECT_EQ(m.num_triangles(), 12u) << ext;
    EXPECT_EQ(m.num_vertices(), 8u) << ext;
    EXPECT_TRUE(fg::mesh_topology(m).oriented()) << ext;
    EXPECT_NEAR(fg::signed_volume(m), fg::signed_volume(ref), 1e-7) << ext;
    // And from memory (stdin path) with a sniffed format.
    const fg::TriangleMesh mm = fg::load_mesh_from_memory(fg::read_all(path), "<stdin>");
    EXPECT_EQ(mm.num_triangles(), 12u) << ext;
  }
  std::filesystem::remove_all(dir);
}

TEST(Mesh, ObjRoundTripKeepsPositions) {
  fg::TriangleMesh ref = box({0.1, 0.2, 0.3}, {0.7, 1.0 / 3.0, 2.0 / 3.0});
  const std::string dir = tmpdir();
  fg::save_mesh(ref, dir + "/b.obj");
  const fg::TriangleMesh m = fg::load_mesh(dir + "/b.obj");
  // assimp stores floats, so exact only to float precision.
  ASSERT_EQ(m.num_vertices(), ref.num_vertices());
  for (const auto& v : m.vertices) {
    double best = 1e300;
    for (const auto& w : ref.vertices) best = std::min(best, (v - w).norm());
    EXPECT_LT(best, 1e-7);
  }
  std::filesystem::remove_all(dir);
}

void expect_input_error(const std::string& bytes, const std::string& needle) {
  try {
    fg::load_mesh_from_memory(bytes, "bad.stl");
    FAIL() << "no error for " << needle;
  } catch (const fg::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.stl: "), std::string::npos) << what;
    EXPECT_NE(what.find(needle), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(Mesh, BadInputs) {
  expect_input_error("", "empty file");
  expect_input_error(std::string("\x01\x02\x03garbage\xff\xfe", 12), "not a readable mesh");
  expect_input_error("v 0 0 0\nv 1 0 0\nv 0 1 0\n", "no triangles");
  expect_input_error("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", "no triangles");
  EXPECT_THROW(fg::load_mesh("/nonexistent/x.stl"), fg::InputError);
  fg::MeshLoadOptions nan;
  nan.scale = std::nan("");
  EXPECT_THROW(fg::load_mesh_from_memory(ascii_stl(box({0, 0, 0}, {1, 1, 1})), "x", nan), fg::InputError);
}

TEST(Mesh, RealBladesAreClosedAndOutward) {
  for (const std::string f : {"rotor37_blade.stl", "rotor67_blade.stl", "rotor37_sector5.stl",
                              "hecc_impeller_sector3.stl", "naca2410_blade.stl",
                              "naca4412_twisted_blade.stl", "cascade3_naca2406.stl"}) {
    if (!std::filesystem::exists(data(f))) GTEST_SKIP() << f << " not in testdata";
    fg::TriangleMesh m = fg::load_mesh(data(f));
    const auto t = fg::mesh_topology(m);
    EXPECT_TRUE(t.oriented()) << f;
    EXPECT_GT(fg::signed_volume(m), 0.0) << f;
    EXPECT_EQ(fg::orient_outward(m), 0u) << f;
  }
}

}  // namespace

#include "envelope/core/mesh.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdint>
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

// The name gives the extension: ".stl" makes a file that is no STL an error of its own.
void expect_input_error(const std::string& bytes, const std::string& needle, const std::string& name = "bad.mesh") {
  try {
    fg::load_mesh_from_memory(bytes, name);
    FAIL() << "no error for " << needle;
  } catch (const fg::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(name + ": "), std::string::npos) << what;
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

// STL and PLY meshes are read by our own strict code (issue 15: assimp crashed on truncated PLY
// meshes, hung on a header cut short, read face rows as vertices); OBJ lines are checked first.
std::string binary_stl(const fg::TriangleMesh& m) {
  std::string b(80, ' ');
  const auto n = static_cast<std::uint32_t>(m.num_triangles());
  b.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : m.triangles) {
    float rec[12] = {0, 0, 0};
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) rec[3 + 3 * k + d] = static_cast<float>(m.vertices[t[k]][d]);
    b.append(reinterpret_cast<const char*>(rec), sizeof rec);
    b.append(2, '\0');
  }
  return b;
}

std::string ply_mesh(const std::string& format, const std::string& faces_header, const std::string& body) {
  return "ply\nformat " + format + " 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n" +
         faces_header + "end_header\n" + body;
}

TEST(Mesh, OwnStlReadersMatchTheMesh) {
  const fg::TriangleMesh ref = box({0.25, -0.5, 0.125}, {0.75, 0.5, 1.0});
  for (const std::string& bytes : {binary_stl(ref), ascii_stl(ref), "solid a\r\n" + ascii_stl(ref).substr(11)}) {
    const fg::TriangleMesh m = fg::load_mesh_from_memory(bytes, "box.stl");
    ASSERT_EQ(m.num_triangles(), 12u);
    ASSERT_EQ(m.num_vertices(), 8u);
    for (std::size_t t = 0; t < 12; ++t)
      for (int k = 0; k < 3; ++k) EXPECT_EQ(m.vertices[m.triangles[t][k]], ref.vertices[ref.triangles[t][k]]);
  }
  // A binary STL whose 80-byte header starts with "solid" (common) is still binary.
  std::string b = binary_stl(ref);
  b.replace(0, 5, "solid");
  EXPECT_EQ(fg::load_mesh_from_memory(b, "box.stl").num_triangles(), 12u);
  // Two solids: both read.
  EXPECT_EQ(fg::load_mesh_from_memory(ascii_stl(ref) + ascii_stl(box({2, 2, 2}, {3, 3, 3})), "two.stl").num_triangles(), 24u);
}

TEST(Mesh, MalformedStlIsOneClearError) {
  const fg::TriangleMesh ref = box({0, 0, 0}, {1, 1, 1});
  const std::string bin = binary_stl(ref), asc = ascii_stl(ref);
  expect_input_error(bin.substr(0, bin.size() - 7), "not a valid STL file: binary STL of 12 triangles must have 684 bytes, file has 677", "bad.stl");
  std::string huge = bin.substr(0, 84);
  const std::uint32_t n = 100000000u;
  huge.replace(80, 4, reinterpret_cast<const char*>(&n), 4);
  huge.replace(0, 5, "solid");
  expect_input_error(huge, "not a valid STL file: binary STL of 100000000 triangles must have 5000000084 bytes, file has 84", "bad.stl");
  expect_input_error(asc.substr(0, asc.rfind("endfacet", asc.size() / 2)), "ascii STL ends early: expected 'endfacet'");
  std::string bad = asc;
  bad.replace(bad.find("vertex 0 0 0"), 12, "vertex 0 x 0");
  expect_input_error(bad, "line 4: not a number 'x'");
  bad = asc;
  bad.replace(bad.find("endloop"), 7, "endlop");
  expect_input_error(bad, "expected 'endloop', got 'endlop'");
  // An unreadable file named .stl never reaches assimp.
  const std::string dir = tmpdir();
  std::ofstream(dir + "/short.stl", std::ios::binary) << "abc";
  try {
    fg::load_mesh(dir + "/short.stl");
    ADD_FAILURE();
  } catch (const fg::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a valid STL file: shorter than a binary STL header"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(Mesh, PlyMeshesThroughTheStrictReader) {
  const std::string faces = "element face 1\nproperty list uchar int vertex_indices\n";
  const std::string verts = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n";
  // A quad is split into a fan; normals need not be unit in a mesh file.
  const fg::TriangleMesh q = fg::load_mesh_from_memory(ply_mesh("ascii", faces, verts + "4 0 1 2 3\n"), "q.ply");
  EXPECT_EQ(q.num_triangles(), 2u);
  EXPECT_NEAR(q.total_area(), 1.0, 1e-12);
  expect_input_error(ply_mesh("ascii", faces, verts + "3 0 1 9\n"), "face 0: vertex index 9 out of range");
  // Vertex count larger than the vertex rows: face rows are not read as vertices.
  expect_input_error(ply_mesh("ascii", faces, "0 0 0\n1 0 0\n1 1 0\n3 0 1 2\n"), "vertex 3: too many values");
  expect_input_error(ply_mesh("ascii", faces, verts), "truncated body");
  // Binary, truncated half-way, and a face count of 255 with no data behind it.
  std::string bin = ply_mesh("binary_little_endian", faces, "");
  for (float f : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 1.f, 1.f, 0.f, 0.f, 1.f, 0.f}) bin.append(reinterpret_cast<const char*>(&f), 4);
  const std::string full = bin + std::string("\x03\0\0\0\0\x01\0\0\0\x02\0\0\0", 13);
  EXPECT_EQ(fg::load_mesh_from_memory(full, "b.ply").num_triangles(), 1u);
  expect_input_error(full.substr(0, full.size() - 20), "truncated body");
  expect_input_error(bin + "\xff" + std::string(12, '\0'), "truncated body");
  // A header cut short is an error, not a hang.
  expect_input_error("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n", "header");
}

TEST(Mesh, ObjPrecheck) {
  std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf";
  for (int i = 0; i < 2000; ++i) obj += " " + std::to_string(1 + i % 3);
  expect_input_error(obj + "\n", "line 4: face with 2000 corners (at most 1024)");
  expect_input_error("v 0 0 0\n# " + std::string(2 << 20, 'x') + "\n", "line 2: longer than 1048576 bytes");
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

// Issue 15: the transform is rigid; a name's extension and its content agree; the checks alone.
TEST(Mesh, RigidTransformAndExtensionMatchContent) {
  const std::string stl = fg::read_all(std::string(FG_SOURCE_DIR) + "/testdata/naca2410_blade.stl");
  fg::MeshLoadOptions scaled;
  scaled.transform(0, 0) = 2.0;
  try {
    fg::load_mesh_from_memory(stl, "b.stl", scaled);
    FAIL() << "no error";
  } catch (const fg::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("b.stl: mesh transform: not rigid (rotation part not orthonormal"), std::string::npos) << e.what();
  }
  fg::MeshLoadOptions mirrored;
  mirrored.transform(0, 0) = -1.0;
  EXPECT_THROW(fg::load_mesh_from_memory(stl, "b.stl", mirrored), fg::InputError);
  fg::MeshLoadOptions rotated;
  rotated.transform.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_GT(fg::load_mesh_from_memory(stl, "b.stl", rotated).triangles.size(), 0u);
  expect_input_error(stl, "not a PLY file (missing 'ply' magic)", "b.ply");
  const std::string ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                          "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  expect_input_error(ply, "a PLY file named .stl", "m.stl");
  EXPECT_EQ(fg::read_mesh_without_assimp(ply, "m.ply").triangles.size(), 1u);
  EXPECT_TRUE(fg::read_mesh_without_assimp("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "m.obj").triangles.empty());
  std::string face = "v 0 0 0\nf";
  for (int i = 0; i < 2000; ++i) face += " 1";
  EXPECT_THROW(fg::read_mesh_without_assimp(face + "\n", "m.obj"), fg::InputError);
}

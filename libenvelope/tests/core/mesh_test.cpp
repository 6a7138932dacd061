#include "envelope/core/mesh.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <cstring>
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
  expect_input_error(std::string("\x01\x02\x03garbage\xff\xfe", 12), "not a mesh format this tool reads");
  expect_input_error("v 0 0 0\nv 1 0 0\nv 0 1 0\n", "no triangles");
  expect_input_error("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", "no triangles");
  EXPECT_THROW(fg::load_mesh("/nonexistent/x.stl"), fg::InputError);
  fg::MeshLoadOptions nan;
  nan.scale = std::nan("");
  EXPECT_THROW(fg::load_mesh_from_memory(ascii_stl(box({0, 0, 0}, {1, 1, 1})), "x", nan), fg::InputError);
}

// STL and PLY meshes are read by our own strict code (assimp crashes on truncated PLY
// meshes, hangs on a header cut short, reads face rows as vertices); OBJ lines are checked first.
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


// The transform is rigid; a name's extension and its content agree; the checks alone.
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
  EXPECT_EQ(fg::read_mesh_without_assimp("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "m.obj").triangles.size(), 1u);
  std::string face = "v 0 0 0\nf";
  for (int i = 0; i < 2000; ++i) face += " 1";
  EXPECT_THROW(fg::read_mesh_without_assimp(face + "\n", "m.obj"), fg::InputError);
}

// ---- The project's own OBJ and OFF readers, the signature list, the checks before assimp --------

// Random triangle soups with distinct random corners: the reference for a writer below. Each
// triangle is given as positions so that the comparison does not depend on vertex numbering.
struct Soup {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
};

Soup random_soup(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  Soup s;
  const int nv = 3 + static_cast<int>(rng() % 40), nt = 1 + static_cast<int>(rng() % 60);
  for (int i = 0; i < nv; ++i) s.vertices.emplace_back(u(rng), u(rng), u(rng));
  for (int t = 0; t < nt; ++t) {
    std::array<int, 3> tri;
    do {
      for (int& k : tri) k = static_cast<int>(rng() % nv);
    } while (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]);
    s.triangles.push_back(tri);
  }
  return s;
}

std::string exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

void expect_same_triangles(const fg::TriangleMesh& m, const Soup& s, const std::string& what) {
  ASSERT_EQ(m.num_triangles(), s.triangles.size()) << what;
  for (std::size_t t = 0; t < s.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      ASSERT_EQ(m.vertices[m.triangles[t][k]], s.vertices[s.triangles[t][k]]) << what << " triangle " << t;
}

// Whitespace of any kind between tokens (tabs too), every corner form, negative indices, comments,
// line continuations: the same triangles, position for position.
TEST(Mesh, ObjReaderReadsEveryCornerFormAndSeparator) {
  std::mt19937_64 rng(11);
  const char* gaps[] = {" ", "\t", "  \t ", "\t\t"};
  for (int trial = 0; trial < 200; ++trial) {
    const Soup s = random_soup(rng);
    std::string obj = "# random soup\nmtllib none.mtl\no soup\n";
    auto gap = [&] { return std::string(gaps[rng() % 4]); };
    for (const auto& v : s.vertices)
      obj += "v" + gap() + exact(v.x()) + gap() + exact(v.y()) + gap() + exact(v.z()) + (rng() % 2 ? "\r\n" : "\n");
    obj += "vt 0 0\nvt 1 0\nvn 0 0 1\ns off\nusemtl x\n";
    const std::size_t nv = s.vertices.size();
    for (const auto& t : s.triangles) {
      obj += rng() % 3 == 0 ? "f\\\n" : "f";
      for (int k = 0; k < 3; ++k) {
        const long long i = rng() % 2 ? t[k] + 1 : static_cast<long long>(t[k]) - static_cast<long long>(nv);
        const std::string idx = std::to_string(i);
        switch (rng() % 4) {
          case 0: obj += gap() + idx; break;
          case 1: obj += gap() + idx + "/2"; break;
          case 2: obj += gap() + idx + "//1"; break;
          default: obj += gap() + idx + "/-1/1"; break;
        }
      }
      obj += rng() % 2 ? " # comment\n" : "\n";
    }
    const fg::TriangleMesh m = fg::read_mesh_without_assimp(obj, "soup.obj");
    expect_same_triangles(m, s, "obj trial " + std::to_string(trial));
    expect_same_triangles(fg::load_mesh_from_memory(obj, "<stdin>"), s, "obj stdin trial " + std::to_string(trial));
  }
}

TEST(Mesh, OffReaderMatchesTheSoup) {
  std::mt19937_64 rng(12);
  for (int trial = 0; trial < 200; ++trial) {
    const Soup s = random_soup(rng);
    const bool colour = rng() % 2;
    std::string off = std::string(colour ? "COFF" : "OFF") + "\n# counts\n" + std::to_string(s.vertices.size()) + "\t" +
                      std::to_string(s.triangles.size()) + " 0\n";
    for (const auto& v : s.vertices)
      off += exact(v.x()) + " " + exact(v.y()) + "\t" + exact(v.z()) + (colour ? " 0.5 0.5 0.5 1\n" : "\n");
    for (const auto& t : s.triangles)
      off += "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) + (colour ? " 1 0 0\n" : "\n");
    expect_same_triangles(fg::load_mesh_from_memory(off, rng() % 2 ? "s.off" : "<stdin>"), s, "off trial " + std::to_string(trial));
  }
}

TEST(Mesh, ObjQuadsAndPolygonsBecomeFans) {
  const fg::TriangleMesh m = fg::load_mesh_from_memory("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 1.5 0\nf 1 2 3 5 4\n", "p.obj");
  ASSERT_EQ(m.num_triangles(), 3u);
  EXPECT_NEAR(m.total_area(), 1.25, 1e-12);
  const fg::TriangleMesh q = fg::load_mesh_from_memory("OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n", "q.off");
  EXPECT_EQ(q.num_triangles(), 2u);
  EXPECT_NEAR(q.total_area(), 1.0, 1e-12);
}

TEST(Mesh, ObjAndOffRefuseWhatTheyCannotRead) {
  const std::string v3 = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  expect_input_error(v3 + "f 1 2 4\n", "line 4: vertex index 4 out of range (3 vertices so far)", "m.obj");
  expect_input_error(v3 + "f 1 2 -4\n", "vertex index -4 out of range", "m.obj");
  expect_input_error(v3 + "f 1 2 0\n", "vertex index 0 out of range", "m.obj");
  expect_input_error(v3 + "f 1/1 2/1 3/1\n", "texture coordinate index 1 out of range (0 texture coordinates so far)", "m.obj");
  expect_input_error(v3 + "f 1//2 2//2 3//2\n", "normal index 2 out of range", "m.obj");
  expect_input_error(v3 + "f 1 2\n", "face with 2 corners (at least 3)", "m.obj");
  expect_input_error(v3 + "f 1 2 x\n", "not a vertex index 'x'", "m.obj");
  expect_input_error("v 0 0\n", "line 1: 'v' needs x y z", "m.obj");
  expect_input_error("v 0 0 1e400\n", "'1e400' is outside the range of a double", "m.obj");
  expect_input_error("v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "vertex 0: non-finite coordinate", "m.obj");
  expect_input_error(v3 + "curv 0 1 1 2\n", "free-form geometry ('curv')", "m.obj");
  expect_input_error(v3 + "frob 1\n", "unknown OBJ statement 'frob'", "m.obj");
  expect_input_error("v 0 0 2e6\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "vertex 0: coordinate 2e+06 m is outside the range |c| <= 1e+06 m", "m.obj");
  // An underflow is 0, not an error.
  EXPECT_EQ(fg::load_mesh_from_memory("v 1e-400 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "m.obj").vertices[0].x(), 0.0);

  const std::string off = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n";
  expect_input_error(off + "3 0 1 3\n", "face 0: vertex index 3 out of range (3 vertices)", "m.off");
  expect_input_error(off + "3 0 1 -1\n", "not a vertex index '-1'", "m.off");
  expect_input_error(off + "2 0 1\n", "face 0: corner count '2'", "m.off");
  expect_input_error(off + "3 0 1\n", "expected 3 vertex indices", "m.off");
  expect_input_error(off + "3 0 1 2\n0 0 0\n", "data after the last face", "m.off");
  expect_input_error(off, "OFF ends early: expected a face line", "m.off");
  expect_input_error("OFF\n100000000 200000000 0\n0 0 0\n", "100000000 vertices and 200000000 faces need at least", "m.off");
  expect_input_error("OFF\n99999999999999999999999 1 0\n", "counts must be non-negative integers", "m.off");
  expect_input_error("4OFF\n1 1 0\n", "OFF variant '4OFF' is not read", "m.off");
  expect_input_error("OFF\n3 1 0\n0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "vertex 0: expected x y z", "m.off");
}

TEST(Mesh, OtherFormatsAreRefusedByTheirSignature) {
  const std::pair<std::string, std::string> others[] = {
      {"Kaydara FBX Binary  \x00\x1a\x00", "(FBX)"},
      {"; FBX 7.4.0 project file\n", "(FBX)"},
      {"HIERARCHY\nROOT Hips\n{\n", "(BVH)"},
      {"AC3Db\nMATERIAL \"\" rgb 1 1 1\n", "(AC3D)"},
      {"xof 0303txt 0032\nFrame {\n", "(DirectX .x)"},
      {"Metric {key {\"distance\"} {float {1}}}\n", "(OpenGEX)"},
      {"BLENDER-v279", "(Blender)"},
      {"<?xml version=\"1.0\"?>\n<X3D/>\n", "(XML)"},
  };
  for (const auto& [bytes, what] : others) {
    expect_input_error(bytes, "not a mesh format this tool reads " + what);
    EXPECT_THROW(fg::read_mesh_without_assimp(bytes, "x"), fg::InputError) << what;
  }
  // A known extension must agree with the content.
  const std::string off = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  expect_input_error(off, "named .obj but its content is OFF", "m.obj");
  expect_input_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "named .off but its content is OBJ", "m.off");
  expect_input_error("{\"asset\":{\"version\":\"2.0\"}}", "named .glb but its content is glTF", "m.glb");
}

std::string glb(const std::string& json, const std::string& bin, std::uint32_t declared_length = 0) {
  std::string j = json;
  while (j.size() % 4) j += ' ';
  std::string b = bin;
  while (b.size() % 4) b += '\0';
  auto u32 = [](std::uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  const std::uint32_t total = static_cast<std::uint32_t>(12 + 8 + j.size() + (b.empty() ? 0 : 8 + b.size()));
  std::string out = "glTF" + u32(2) + u32(declared_length ? declared_length : total) + u32(static_cast<std::uint32_t>(j.size())) +
                    u32(0x4E4F534Au) + j;
  if (!b.empty()) out += u32(static_cast<std::uint32_t>(b.size())) + u32(0x004E4942u) + b;
  return out;
}

TEST(Mesh, GltfAndGlbAreCheckedBeforeAssimp) {
  const fg::TriangleMesh ref = box({0, 0, 0}, {1, 2, 3});
  const std::string dir = tmpdir();
  fg::save_mesh(ref, dir + "/b.gltf");
  const std::string gltf = fg::read_all(dir + "/b.gltf");
  for (const fg::TriangleMesh& m : {fg::load_mesh(dir + "/b.gltf"), fg::load_mesh_from_memory(gltf, "<stdin>")}) {
    EXPECT_EQ(m.num_triangles(), 12u);
    EXPECT_NEAR(fg::signed_volume(m), 6.0, 1e-6);
  }
  fg::save_mesh(ref, dir + "/b.glb");
  const std::string good = fg::read_all(dir + "/b.glb");
  EXPECT_EQ(fg::load_mesh_from_memory(good, "b.glb").num_triangles(), 12u);
  std::filesystem::remove_all(dir);

  std::string lying = good;
  const std::uint32_t more = static_cast<std::uint32_t>(good.size() + 100);
  std::memcpy(lying.data() + 8, &more, 4);
  expect_input_error(lying, "GLB header says " + std::to_string(more) + " bytes, the file has " + std::to_string(good.size()), "b.glb");
  std::string huge_json = good;
  const std::uint32_t big = 0xF0000000u;
  std::memcpy(huge_json.data() + 12, &big, 4);
  expect_input_error(huge_json, "GLB chunk 0: length 4026531840 runs past the end of the file", "b.glb");
  expect_input_error(good.substr(0, 16), "GLB shorter than its 20-byte header", "b.glb");
  const std::string deep = "{\"asset\":{\"version\":\"2.0\"},\"extras\":" + std::string(300000, '[') + std::string(300000, ']') + "}";
  expect_input_error(deep, "JSON nested deeper than 128 levels", "d.gltf");
  expect_input_error(glb(deep, ""), "JSON nested deeper than 128 levels", "d.glb");
  const std::string head = "{\"asset\":{\"version\":\"2.0\"},";
  expect_input_error(glb(head + "\"buffers\":[{\"byteLength\":1000000}]}", std::string(12, '\0')),
                     "buffers[0].byteLength 1000000 is more than the 12 bytes behind it", "b.glb");
  expect_input_error(glb(head + "\"buffers\":[{\"byteLength\":12}],\"bufferViews\":[{\"buffer\":0,\"byteLength\":24}]}",
                         std::string(12, '\0')),
                     "bufferViews[0]: bytes 0 + 24 run past buffer 0 (12 bytes)", "b.glb");
  expect_input_error(glb(head + "\"buffers\":[{\"byteLength\":12}],\"bufferViews\":[{\"buffer\":0,\"byteLength\":12}],"
                                "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":1000000000,\"type\":\"VEC3\"}]}",
                         std::string(12, '\0')),
                     "accessors[0]: 1000000000 elements of 12 bytes run past bufferView 0 (12 bytes)", "b.glb");
  expect_input_error(head + "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":5}}]}]}",
                     "attribute POSITION accessor out of range", "m.gltf");
  expect_input_error("{\"asset\":{\"version\":\"1.0\"}}", "glTF version '1.0' is not read", "m.gltf");
  expect_input_error(head + "\"buffers\":[{\"byteLength\":12,\"uri\":\"b.bin\"}]}", "cannot be read from stdin");
}

TEST(Mesh, ColladaNestingAndCountsAreChecked) {
  std::string deep = "<?xml version=\"1.0\"?>\n<COLLADA version=\"1.4.1\">";
  for (int i = 0; i < 200000; ++i) deep += "<node>";
  expect_input_error(deep, "XML nested deeper than 128 levels");
  expect_input_error("<?xml version=\"1.0\"?>\n<COLLADA><float_array count=\"99999999999\">0 0 0</float_array></COLLADA>",
                     "COLLADA count=\"99999999999\" is more than the file's");
  // A sane file passes the checks (and then assimp reads it).
  const std::string dae = "<?xml version=\"1.0\"?>\n<COLLADA version=\"1.4.1\"><library_geometries><geometry id=\"g\">"
                          "<mesh><source id=\"p\"><float_array id=\"pa\" count=\"9\">0 0 0 1 0 0 0 1 0</float_array>"
                          "</source></mesh></geometry></library_geometries></COLLADA>\n";
  EXPECT_TRUE(fg::read_mesh_without_assimp(dae, "t.dae").triangles.empty());
}

}  // namespace

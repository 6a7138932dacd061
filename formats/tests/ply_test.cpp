// Tests for formats/ply.hpp. Files are built by hand here (byte by byte for binary), so the
// reader is checked against an encoding independent of write_ply.
#include "formats/ply.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include "formats/error.hpp"
#include "formats/io.hpp"

namespace fs = std::filesystem;
using fg::InputError;
using fg::PlyEncoding;
using fg::PlyScalar;
using fg::PointCloud;

namespace {

PointCloud read_str(const std::string& data, const fg::PlyReadOptions& opt = {}) {
  std::istringstream in(data, std::ios::binary);
  return fg::read_ply(in, "x.ply", opt);
}

// The exact message of the InputError thrown by reading `data`, or "" if none.
std::string error_of(const std::string& data, const fg::PlyReadOptions& opt = {}) {
  try {
    read_str(data, opt);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Appends the bytes of v, most significant first when big, else least significant first.
template <typename T>
void put(std::string& s, T v, bool big) {
  using U = std::conditional_t<sizeof(T) == 1, std::uint8_t,
                               std::conditional_t<sizeof(T) == 2, std::uint16_t,
                                                  std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>>;
  const U u = std::bit_cast<U>(v);
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    const std::size_t shift = 8 * (big ? sizeof(T) - 1 - i : i);
    s += static_cast<char>((u >> shift) & 0xff);
  }
}

std::string header(const std::string& format, const std::string& body_lines) {
  return "ply\nformat " + format + " 1.0\n" + body_lines + "end_header\n";
}

const std::string kXYZN =
    "property float x\nproperty float y\nproperty float z\n"
    "property float nx\nproperty float ny\nproperty float nz\n";

// A binary little-endian float cloud with the given (x y z nx ny nz) rows.
std::string le_float_cloud(const std::vector<std::array<float, 6>>& rows) {
  std::string s = header("binary_little_endian", "element vertex " + std::to_string(rows.size()) + "\n" + kXYZN);
  for (const auto& r : rows)
    for (float v : r) put(s, v, false);
  return s;
}

PointCloud random_cloud(std::size_t n, unsigned seed, bool normals, bool labels) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::normal_distribution<double> g;
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    c.points.emplace_back(u(rng), u(rng), u(rng) * 1e-3);
    if (normals) c.normals.push_back(Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized());
    if (labels) c.labels.push_back(static_cast<int>(rng() % 7) - 1);
  }
  c.comments = {"fghocbf k 6 alpha 0.37 seed 1", "", "second comment"};
  return c;
}

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag) {
    path = fs::temp_directory_path() / ("fg_ply_test_" + std::to_string(::getpid()) + "_" + tag);
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::size_t entries() const {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(path), fs::directory_iterator()));
  }
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// Round trips

class PlyRoundTrip : public ::testing::TestWithParam<std::tuple<PlyEncoding, PlyScalar>> {};

TEST_P(PlyRoundTrip, EveryEncodingAndScalar) {
  const auto [enc, scalar] = GetParam();
  for (int variant = 0; variant < 4; ++variant) {
    const bool normals = variant & 1, labels = variant & 2;
    const PointCloud c = random_cloud(257, 7 + variant, normals, labels);
    std::stringstream ss(std::ios::in | std::ios::out | std::ios::binary);
    fg::write_ply(ss, c, {enc, scalar});
    const PointCloud r = read_str(ss.str(), {.require_normals = false});
    ASSERT_EQ(r.size(), c.size());
    ASSERT_EQ(r.has_normals(), normals);
    ASSERT_EQ(r.has_labels(), labels);
    EXPECT_EQ(r.comments, c.comments);
    for (std::size_t i = 0; i < c.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        if (scalar == PlyScalar::float64) {
          ASSERT_TRUE(same_bits(r.points[i][k], c.points[i][k])) << i << " " << k;
          if (normals) {
            ASSERT_TRUE(same_bits(r.normals[i][k], c.normals[i][k]));
          }
        } else {
          ASSERT_EQ(r.points[i][k], static_cast<double>(static_cast<float>(c.points[i][k]))) << i << " " << k;
          if (normals) {
            ASSERT_EQ(r.normals[i][k], static_cast<double>(static_cast<float>(c.normals[i][k])));
          }
        }
      }
      if (labels) {
        ASSERT_EQ(r.labels[i], c.labels[i]);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(All, PlyRoundTrip,
                         ::testing::Combine(::testing::Values(PlyEncoding::binary_little_endian,
                                                              PlyEncoding::binary_big_endian, PlyEncoding::ascii),
                                            ::testing::Values(PlyScalar::float32, PlyScalar::float64)));

// ---------------------------------------------------------------------------------------------
// Faces (the mesh cloud of fg-sample --mesh-vertices)

namespace {
std::vector<std::array<int, 3>> random_faces(std::size_t n_vertices, std::size_t n_faces, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::array<int, 3>> f;
  while (f.size() < n_faces) {
    const int a = int(rng() % n_vertices), b = int(rng() % n_vertices), c = int(rng() % n_vertices);
    if (a != b && b != c && a != c) f.push_back({a, b, c});
  }
  return f;
}
// A little-endian float cloud of `n` vertices (0 0 0 0 0 1) followed by a face element whose
// list has count type `ct`, index type `it` and name `prop`; rows are written as given.
template <typename C, typename I>
std::string le_faces(std::size_t n, const std::string& ct, const std::string& it, const std::string& prop,
                     const std::vector<std::vector<long long>>& rows) {
  std::string s = header("binary_little_endian", "element vertex " + std::to_string(n) + "\n" + kXYZN +
                                                     "element face " + std::to_string(rows.size()) +
                                                     "\nproperty list " + ct + " " + it + " " + prop + "\n");
  for (std::size_t i = 0; i < n; ++i)
    for (float v : {0.f, 0.f, 0.f, 0.f, 0.f, 1.f}) put(s, v, false);
  for (const auto& r : rows) {
    put(s, static_cast<C>(r.size()), false);
    for (long long v : r) put(s, static_cast<I>(v), false);
  }
  return s;
}
}  // namespace

TEST_P(PlyRoundTrip, FacesInEveryEncoding) {
  const auto [enc, scalar] = GetParam();
  for (int variant = 0; variant < 2; ++variant) {
    PointCloud c = random_cloud(300, 11 + variant, true, variant == 1);
    c.faces = random_faces(c.size(), 517, 5 + variant);
    std::stringstream ss(std::ios::in | std::ios::out | std::ios::binary);
    fg::write_ply(ss, c, {enc, scalar});
    const PointCloud r = read_str(ss.str());
    ASSERT_EQ(r.size(), c.size());
    EXPECT_EQ(r.faces, c.faces);
    EXPECT_EQ(r.has_labels(), variant == 1);
    for (std::size_t i = 0; i < c.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        const double want = scalar == PlyScalar::float64 ? c.points[i][k] : double(float(c.points[i][k]));
        ASSERT_EQ(r.points[i][k], want);
      }
    // Written again it is the same file.
    std::stringstream again(std::ios::in | std::ios::out | std::ios::binary);
    fg::write_ply(again, r, {enc, scalar});
    if (scalar == PlyScalar::float64) {
      EXPECT_EQ(again.str(), ss.str());
    }
  }
}

TEST(Ply, WriterFaceElementLayout) {
  PointCloud c;
  c.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  c.faces = {{0, 1, 2}};
  std::ostringstream out(std::ios::binary);
  fg::write_ply(out, c, {PlyEncoding::binary_big_endian, PlyScalar::float32});
  std::string expect = header("binary_big_endian",
                              "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                              "element face 1\nproperty list uchar int vertex_indices\n");
  for (float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) put(expect, v, true);
  put(expect, std::uint8_t{3}, true);
  for (std::int32_t v : {0, 1, 2}) put(expect, v, true);
  EXPECT_EQ(out.str(), expect);
  std::ostringstream a;
  fg::write_ply(a, c, {PlyEncoding::ascii, PlyScalar::float64});
  EXPECT_EQ(a.str(), header("ascii", "element vertex 3\nproperty double x\nproperty double y\nproperty double z\n"
                                     "element face 1\nproperty list uchar int vertex_indices\n") +
                         "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  // Without faces the file has no face element (unchanged format).
  c.faces.clear();
  std::ostringstream b;
  fg::write_ply(b, c, {PlyEncoding::ascii, PlyScalar::float64});
  EXPECT_EQ(b.str().find("face"), std::string::npos);
}

TEST(Ply, FacesOfEveryIntegerTypeAndBothNames) {
  const std::vector<std::vector<long long>> rows{{0, 1, 2}, {3, 2, 1}};
  const std::vector<std::array<int, 3>> want{{0, 1, 2}, {3, 2, 1}};
  EXPECT_EQ(read_str(le_faces<std::uint8_t, std::int32_t>(4, "uchar", "int", "vertex_indices", rows)).faces, want);
  EXPECT_EQ(read_str(le_faces<std::uint8_t, std::uint32_t>(4, "uint8", "uint", "vertex_index", rows)).faces, want);
  EXPECT_EQ(read_str(le_faces<std::int32_t, std::uint16_t>(4, "int", "ushort", "vertex_indices", rows)).faces, want);
  EXPECT_EQ(read_str(le_faces<std::uint16_t, std::int8_t>(4, "ushort", "char", "vertex_indices", rows)).faces, want);
  EXPECT_EQ(read_str(le_faces<std::int8_t, std::int16_t>(4, "char", "short", "vertex_index", rows)).faces, want);
  // Big-endian by hand, with an extra face property before the list.
  std::string s = header("binary_big_endian", "element vertex 3\n" + kXYZN +
                                                  "element face 1\nproperty uchar flags\nproperty list ushort uint vertex_indices\n"
                                                  "element extra 1\nproperty int w\n");
  for (int i = 0; i < 3; ++i)
    for (float v : {float(i), 0.f, 0.f, 0.f, 0.f, 1.f}) put(s, v, true);
  put(s, std::uint8_t{7}, true);
  put(s, std::uint16_t{3}, true);
  for (std::uint32_t v : {2u, 0u, 1u}) put(s, v, true);
  put(s, std::int32_t{-9}, true);
  EXPECT_EQ(read_str(s).faces, (std::vector<std::array<int, 3>>{{2, 0, 1}}));
  // Ascii, face element before the vertex element.
  const std::string a = "ply\nformat ascii 1.0\nelement face 2\nproperty list uchar int vertex_indices\n"
                        "element vertex 3\nproperty double x\nproperty double y\nproperty double z\nend_header\n"
                        "3 0 1 2\n3 2 1 0\n0 0 0\n1 0 0\n0 1 0\n";
  EXPECT_EQ(read_str(a, {.require_normals = false}).faces, (std::vector<std::array<int, 3>>{{0, 1, 2}, {2, 1, 0}}));
  // A face element without a vertex index list is skipped, as before.
  const std::string other = header("ascii", "element vertex 1\n" + kXYZN + "element face 1\nproperty int w\n") +
                            "0 0 0 0 0 1\n5\n";
  EXPECT_TRUE(read_str(other).faces.empty());
}

TEST(PlyMalformed, FaceNotATriangle) {
  EXPECT_EQ(error_of(le_faces<std::uint8_t, std::int32_t>(4, "uchar", "int", "vertex_indices", {{0, 1, 2}, {0, 1, 2, 3}})),
            "x.ply: face 1: has 4 vertices, expected 3");
  EXPECT_EQ(error_of(header("ascii", "element vertex 3\n" + kXYZN +
                                         "element face 1\nproperty list uchar int vertex_indices\n") +
                     "0 0 0 0 0 1\n0 0 0 0 0 1\n0 0 0 0 0 1\n2 0 1\n"),
            "x.ply: face 0: has 2 vertices, expected 3");
}

TEST(PlyMalformed, FaceIndexOutOfRange) {
  EXPECT_EQ(error_of(le_faces<std::uint8_t, std::int32_t>(3, "uchar", "int", "vertex_indices", {{0, 1, 3}})),
            "x.ply: face 0: vertex index 3 out of range (3 vertices)");
  EXPECT_EQ(error_of(le_faces<std::uint8_t, std::int32_t>(3, "uchar", "int", "vertex_indices", {{0, 1, 2}, {-1, 1, 2}})),
            "x.ply: face 1: vertex index -1 out of range (3 vertices)");
  EXPECT_EQ(error_of(header("ascii", "element vertex 3\n" + kXYZN +
                                         "element face 1\nproperty list uchar uint vertex_indices\n") +
                     "0 0 0 0 0 1\n0 0 0 0 0 1\n0 0 0 0 0 1\n3 0 1 4000000000\n"),
            "x.ply: face 0: vertex index 4000000000 out of range (3 vertices)");
}

TEST(PlyMalformed, FaceDegenerate) {
  EXPECT_EQ(error_of(le_faces<std::uint8_t, std::int32_t>(3, "uchar", "int", "vertex_indices", {{0, 1, 2}, {2, 1, 2}})),
            "x.ply: face 1: repeated vertex index 2");
  EXPECT_EQ(error_of(le_faces<std::uint8_t, std::int32_t>(3, "uchar", "int", "vertex_indices", {{1, 1, 0}})),
            "x.ply: face 0: repeated vertex index 1");
}

TEST(PlyMalformed, FaceIndexType) {
  EXPECT_EQ(error_of(header("ascii", "element vertex 0\n" + kXYZN +
                                         "element face 0\nproperty list uchar float vertex_indices\n")),
            "x.ply: element face: property vertex_indices has type float, expected an integer type");
  EXPECT_EQ(error_of(header("ascii", "element vertex 0\n" + kXYZN + "element face 0\nproperty int vertex_index\n")),
            "x.ply: element face: property vertex_index is a scalar, expected a list");
}

TEST(Ply, WriterRejectsBadFaces) {
  PointCloud c;
  c.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  c.faces = {{0, 1, 3}};
  std::ostringstream out;
  EXPECT_THROW(fg::write_ply(out, c), std::invalid_argument);
  c.faces = {{0, 1, 1}};
  EXPECT_THROW(fg::write_ply(out, c), std::invalid_argument);
  EXPECT_TRUE(out.str().empty());
}

TEST(Ply, WriterHeaderAndBinaryLayout) {
  PointCloud c;
  c.points = {{1.5, -2.0, 0.25}};
  c.normals = {{0, 0, 1}};
  c.labels = {3};
  c.comments = {"fghocbf k 6"};
  std::ostringstream out(std::ios::binary);
  fg::write_ply(out, c);  // defaults: binary little endian, double
  std::string expect = header("binary_little_endian",
                              "comment fghocbf k 6\nelement vertex 1\n"
                              "property double x\nproperty double y\nproperty double z\n"
                              "property double nx\nproperty double ny\nproperty double nz\n"
                              "property int label\n");
  for (double v : {1.5, -2.0, 0.25, 0.0, 0.0, 1.0}) put(expect, v, false);
  put(expect, std::int32_t{3}, false);
  EXPECT_EQ(out.str(), expect);
}

TEST(Ply, WriterAsciiText) {
  PointCloud c;
  c.points = {{0.1, 1e-300, -3}};
  c.normals = {{1, 0, 0}};
  std::ostringstream out;
  fg::write_ply(out, c, {PlyEncoding::ascii, PlyScalar::float64});
  EXPECT_EQ(out.str(), header("ascii",
                              "element vertex 1\nproperty double x\nproperty double y\nproperty double z\n"
                              "property double nx\nproperty double ny\nproperty double nz\n") +
                           "0.1 1e-300 -3 1 0 0\n");
  std::ostringstream outf;
  fg::write_ply(outf, c, {PlyEncoding::ascii, PlyScalar::float32});
  EXPECT_NE(outf.str().find("\n0.1 0 -3 1 0 0\n"), std::string::npos) << outf.str();
}

TEST(Ply, EmptyCloudRoundTrips) {
  PointCloud c;
  for (auto enc : {PlyEncoding::binary_little_endian, PlyEncoding::ascii}) {
    std::ostringstream out(std::ios::binary);
    fg::write_ply(out, c, {enc, PlyScalar::float64});
    const auto r = read_str(out.str(), {.require_normals = false});
    EXPECT_EQ(r.size(), 0u);
  }
}

// ---------------------------------------------------------------------------------------------
// Reading what other writers produce

TEST(Ply, AsciiAnyPropertyOrderExtraPropertiesAndElements) {
  const std::string data =
      "ply\r\nformat ascii 1.0\r\ncomment made by hand\r\nobj_info scanner 3\r\n"
      "element vertex 2\r\n"
      "property double nz\r\nproperty float x\r\nproperty uchar red\r\nproperty int label\r\n"
      "property float ny\r\nproperty list uchar int idx\r\nproperty double y\r\nproperty float nx\r\n"
      "property double z\r\n"
      "element edge 1\r\nproperty list uchar int vertex_indices\r\n"
      "end_header\r\n"
      "1 0.5 255 2 0 3 1 2 3 -1.25 0 1e-3\r\n"
      "\r\n"
      "0 -0.5 0 -1 1 0 2.5 0 +7\r\n"
      "3 0 1 1\r\n";
  const PointCloud c = read_str(data, {.require_labels = true});
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.comments, std::vector<std::string>{"made by hand"});
  EXPECT_EQ(c.points[0], Eigen::Vector3d(0.5, -1.25, 1e-3));
  EXPECT_EQ(c.normals[0], Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(c.labels[0], 2);
  EXPECT_EQ(c.points[1], Eigen::Vector3d(-0.5, 2.5, 7));
  EXPECT_EQ(c.normals[1], Eigen::Vector3d(0, 1, 0));
  EXPECT_EQ(c.labels[1], -1);
}

TEST(Ply, BigEndianBuiltByHand) {
  std::string s = header("binary_big_endian",
                         "comment big\nelement vertex 2\n"
                         "property short skip_a\nproperty double y\nproperty float nx\nproperty float ny\n"
                         "property uint skip_b\nproperty float nz\nproperty double x\nproperty uchar label\n"
                         "property float z\nproperty list uchar uint neighbours\n"
                         "element extra 2\nproperty double w\nproperty list ushort float vals\n");
  const double y0 = 0.1, x0 = -1e-7;
  const float z0 = 3.25f;
  put(s, std::int16_t{-5}, true);
  put(s, y0, true);
  put(s, 0.6f, true);
  put(s, 0.8f, true);
  put(s, std::uint32_t{0xdeadbeef}, true);
  put(s, 0.0f, true);
  put(s, x0, true);
  put(s, std::uint8_t{4}, true);
  put(s, z0, true);
  put(s, std::uint8_t{2}, true);
  put(s, std::uint32_t{1}, true);
  put(s, std::uint32_t{2}, true);
  // second vertex
  put(s, std::int16_t{7}, true);
  put(s, 2.0, true);
  put(s, 0.0f, true);
  put(s, -1.0f, true);
  put(s, std::uint32_t{0}, true);
  put(s, 0.0f, true);
  put(s, 1.0, true);
  put(s, std::uint8_t{0}, true);
  put(s, -4.5f, true);
  put(s, std::uint8_t{0}, true);
  // element extra
  put(s, 1.0, true);
  put(s, std::uint16_t{1}, true);
  put(s, 9.0f, true);
  put(s, 2.0, true);
  put(s, std::uint16_t{0}, true);

  const PointCloud c = read_str(s);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.comments, std::vector<std::string>{"big"});
  EXPECT_TRUE(same_bits(c.points[0].x(), x0));
  EXPECT_TRUE(same_bits(c.points[0].y(), y0));
  EXPECT_EQ(c.points[0].z(), static_cast<double>(z0));
  EXPECT_EQ(c.normals[0], Eigen::Vector3d(static_cast<double>(0.6f), static_cast<double>(0.8f), 0.0));
  EXPECT_EQ(c.labels[0], 4);
  EXPECT_EQ(c.points[1], Eigen::Vector3d(1.0, 2.0, -4.5));
  EXPECT_EQ(c.normals[1], Eigen::Vector3d(0, -1, 0));
  EXPECT_EQ(c.labels[1], 0);

  // The same cloud little-endian, by the writer, reads back the same.
  std::ostringstream out(std::ios::binary);
  fg::write_ply(out, c);
  const PointCloud d = read_str(out.str());
  EXPECT_EQ(d.points, c.points);
  EXPECT_EQ(d.normals, c.normals);
  EXPECT_EQ(d.labels, c.labels);
}

TEST(Ply, LabelOfEveryIntegerType) {
  struct Case {
    const char* type;
    int size;
    bool is_signed;
  };
  const Case cases[] = {{"char", 1, true},    {"uchar", 1, false},  {"short", 2, true},  {"ushort", 2, false},
                        {"int", 4, true},     {"uint", 4, false},   {"int8", 1, true},   {"uint8", 1, false},
                        {"int16", 2, true},   {"uint16", 2, false}, {"int32", 4, true},  {"uint32", 4, false}};
  for (const auto& cs : cases) {
    for (bool big : {false, true}) {
      std::string s = header(big ? "binary_big_endian" : "binary_little_endian",
                             "element vertex 2\nproperty double x\nproperty double y\nproperty double z\n"
                             "property " + std::string(cs.type) + " label\n");
      const std::int64_t first = cs.is_signed ? -1 : 5;
      for (std::int64_t lab : {first, std::int64_t{100}}) {
        for (double v : {1.0, 2.0, 3.0}) put(s, v, big);
        if (cs.size == 1) put(s, static_cast<std::uint8_t>(lab), big);
        if (cs.size == 2) put(s, static_cast<std::uint16_t>(lab), big);
        if (cs.size == 4) put(s, static_cast<std::uint32_t>(lab), big);
      }
      const PointCloud c = read_str(s, {.require_normals = false, .require_labels = true});
      ASSERT_EQ(c.labels, (std::vector<int>{static_cast<int>(first), 100})) << cs.type << " big=" << big;
      EXPECT_FALSE(c.has_normals());
    }
  }
}

TEST(Ply, WithoutNormalsWhenAllowed) {
  const std::string data = header("ascii", "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n") +
                           "1 2 3\n";
  EXPECT_EQ(error_of(data), "x.ply: element vertex: property nx missing");
  const PointCloud c = read_str(data, {.require_normals = false});
  EXPECT_EQ(c.points[0], Eigen::Vector3d(1, 2, 3));
  EXPECT_FALSE(c.has_normals());
}

TEST(Ply, NormalWithinToleranceAccepted) {
  const double len = 1 + 0.9e-4;
  const PointCloud c = read_str(header("ascii", "element vertex 1\nproperty double x\nproperty double y\n"
                                                "property double z\nproperty double nx\nproperty double ny\n"
                                                "property double nz\n") +
                                "0 0 0 0 " + fg::format_double(len) + " 0\n");
  EXPECT_EQ(c.normals[0].y(), len);
}

TEST(Ply, ReadFromPathAndWriteAtomically) {
  TempDir dir("path");
  const PointCloud c = random_cloud(10, 3, true, true);
  const std::string p = (dir.path / "c.ply").string();
  fg::write_ply(p, c);
  const PointCloud r = fg::read_ply(p);
  EXPECT_EQ(r.points, c.points);
  EXPECT_EQ(r.labels, c.labels);
  EXPECT_EQ(dir.entries(), 1u);
  // Refuses to overwrite its input; the file is intact.
  EXPECT_THROW(fg::write_ply(p, c, {PlyEncoding::ascii}, {p}), InputError);
  EXPECT_EQ(fg::read_ply(p).points, c.points);
  try {
    fg::read_ply((dir.path / "missing.ply").string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir.path / "missing.ply").string() + ": cannot open: No such file or directory");
  }
}

TEST(Ply, WriterRejectsInconsistentCloudAndWritesNothing) {
  TempDir dir("bad");
  const std::string p = (dir.path / "out.ply").string();
  PointCloud c = random_cloud(5, 1, true, true);
  c.normals.pop_back();
  EXPECT_THROW(fg::write_ply(p, c), std::invalid_argument);
  c = random_cloud(5, 1, true, true);
  c.labels.push_back(0);
  EXPECT_THROW(fg::write_ply(p, c), std::invalid_argument);
  c = random_cloud(5, 1, true, false);
  c.normals[2] *= 2;
  EXPECT_THROW(fg::write_ply(p, c), std::invalid_argument);
  c = random_cloud(5, 1, false, false);
  c.points[1].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(fg::write_ply(p, c), std::invalid_argument);
  c = random_cloud(5, 1, false, false);
  c.points[1].x() = 1e300;
  EXPECT_THROW(fg::write_ply(p, c, {PlyEncoding::binary_little_endian, PlyScalar::float32}), std::invalid_argument);
  c = random_cloud(5, 1, false, true);
  c.labels[0] = -2;
  EXPECT_THROW(fg::write_ply(p, c), std::invalid_argument);
  c = random_cloud(5, 1, false, false);
  c.comments = {"two\nlines"};
  EXPECT_THROW(fg::write_ply(p, c), std::invalid_argument);
  EXPECT_EQ(dir.entries(), 0u);  // no output, no temporary
}

// ---------------------------------------------------------------------------------------------
// Malformed input: one test per kind, exact message.

TEST(PlyMalformed, EmptyFile) { EXPECT_EQ(error_of(""), "x.ply: empty file"); }

TEST(PlyMalformed, WrongMagic) {
  EXPECT_EQ(error_of("solid blade\nfacet normal 0 0 1\n"), "x.ply: not a PLY file (missing 'ply' magic)");
  EXPECT_EQ(error_of("plyx\n"), "x.ply: not a PLY file (missing 'ply' magic)");
}

TEST(PlyMalformed, BinaryGarbage) {
  std::mt19937 rng(42);
  std::string junk;
  for (int i = 0; i < 4096; ++i) junk += static_cast<char>(rng() & 0xff);
  EXPECT_EQ(error_of(junk), "x.ply: not a PLY file (missing 'ply' magic)");
  // Garbage after a valid magic line is caught in the header.
  const std::string e = error_of("ply\n" + junk);
  EXPECT_EQ(e.rfind("x.ply: header", 0), 0u) << e;
  for (char ch : e) EXPECT_TRUE(ch >= 0x20 && ch < 0x7f) << e;
  // Garbage as the body of a valid header: too short, or too long.
  const std::string hdr = header("binary_little_endian", "element vertex 1000\n" + kXYZN);
  EXPECT_EQ(error_of(hdr + junk), "x.ply: vertex 170: truncated body (file ends after 170 of 1000)");
}

TEST(PlyMalformed, UnsupportedFormat) {
  EXPECT_EQ(error_of("ply\nformat binary_middle_endian 1.0\nend_header\n"),
            "x.ply: header line 2: unsupported format 'binary_middle_endian'");
  EXPECT_EQ(error_of("ply\nformat ascii 2.0\nend_header\n"), "x.ply: header line 2: unsupported PLY version '2.0'");
  EXPECT_EQ(error_of("ply\nelement vertex 1\nend_header\n"),
            "x.ply: header line 2: expected the format line, got 'element'");
}

TEST(PlyMalformed, MissingEndHeader) {
  EXPECT_EQ(error_of("ply\nformat ascii 1.0\nelement vertex 1\n" + kXYZN), "x.ply: header: missing end_header");
  EXPECT_EQ(error_of("ply\nformat ascii 1.0\nelement vertex 0\nend_hea"), "x.ply: header: missing end_header");
}

TEST(PlyMalformed, BadHeaderLines) {
  EXPECT_EQ(error_of("ply\nformat ascii 1.0\nelement vertex -3\nend_header\n"),
            "x.ply: header line 3: bad count '-3' for element vertex");
  EXPECT_EQ(error_of("ply\nformat ascii 1.0\nelement vertex many\nend_header\n"),
            "x.ply: header line 3: bad count 'many' for element vertex");
  EXPECT_EQ(error_of("ply\nformat ascii 1.0\nelement vertex 99999999999999999999999\nend_header\n"),
            "x.ply: header line 3: bad count '99999999999999999999999' for element vertex");
  EXPECT_EQ(error_of("ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n"),
            "x.ply: header line 4: unknown property type 'float128'");
  EXPECT_EQ(error_of("ply\nformat ascii 1.0\nproperty float x\nend_header\n"),
            "x.ply: header line 3: property before any element");
  EXPECT_EQ(error_of("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty double x\nend_header\n"),
            "x.ply: header line 5: duplicate property 'x' in element vertex");
  EXPECT_EQ(error_of("ply\nformat ascii 1.0\nelemnt vertex 1\nend_header\n"),
            "x.ply: header line 3: unknown keyword 'elemnt'");
  EXPECT_EQ(error_of("ply\nformat ascii 1.0\nelement face 0\nend_header\n"), "x.ply: header: no element vertex");
}

TEST(PlyMalformed, MissingProperty) {
  EXPECT_EQ(error_of(header("ascii", "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                                     "property float ny\nproperty float nz\n") +
                     "0 0 0 0 1\n"),
            "x.ply: element vertex: property nx missing");
  EXPECT_EQ(error_of(header("ascii", "element vertex 1\nproperty float x\nproperty float z\n") + "0 0\n",
                     {.require_normals = false}),
            "x.ply: element vertex: property y missing");
  EXPECT_EQ(error_of(header("ascii", "element vertex 0\n" + kXYZN), {.require_labels = true}),
            "x.ply: element vertex: property label missing");
}

TEST(PlyMalformed, WrongPropertyType) {
  EXPECT_EQ(error_of(header("ascii", "element vertex 0\nproperty int x\nproperty float y\nproperty float z\n"),
                     {.require_normals = false}),
            "x.ply: element vertex: property x has type int, expected float or double");
  EXPECT_EQ(error_of(header("ascii", "element vertex 0\n" + kXYZN + "property float label\n")),
            "x.ply: element vertex: property label has type float, expected an integer type");
  EXPECT_EQ(error_of(header("ascii", "element vertex 0\n" + kXYZN + "property list uchar int label\n")),
            "x.ply: element vertex: property label is a list, expected a scalar");
}

TEST(PlyMalformed, NaN) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(error_of(le_float_cloud({{0, 0, 0, 0, 0, 1}, {1, nan, 0, 0, 0, 1}})),
            "x.ply: vertex 1: y is not finite (nan)");
  EXPECT_EQ(error_of(header("ascii", "element vertex 1\n" + kXYZN) + "0 0 nan 0 0 1\n"),
            "x.ply: vertex 0: z is not finite (nan)");
  EXPECT_EQ(error_of(header("ascii", "element vertex 1\n" + kXYZN) + "0 0 0 0 0 inf\n"),
            "x.ply: vertex 0: nz is not finite (inf)");
  // 1e39 does not fit a float: not finite rather than silently clamped.
  EXPECT_EQ(error_of(header("ascii", "element vertex 1\n" + kXYZN) + "1e39 0 0 0 0 1\n"),
            "x.ply: vertex 0: x is not finite (inf)");
}

TEST(PlyMalformed, ZeroNormal) {
  EXPECT_EQ(error_of(le_float_cloud({{0, 0, 0, 0, 0, 1}, {0, 0, 0, 0, 0, 1}, {1, 2, 3, 0, 0, 0}})),
            "x.ply: vertex 2: normal has length 0");
}

TEST(PlyMalformed, NonUnitNormal) {
  EXPECT_EQ(error_of(le_float_cloud({{0, 0, 0, 0, 0.5f, 0}})), "x.ply: vertex 0: normal has length 0.5");
  EXPECT_EQ(error_of(header("ascii", "element vertex 1\n" + kXYZN) + "0 0 0 0 1.0002 0\n"),
            "x.ply: vertex 0: normal has length " + fg::format_double(static_cast<double>(1.0002f)));
}

TEST(PlyMalformed, LabelOutOfRange) {
  EXPECT_EQ(error_of(header("ascii", "element vertex 1\n" + kXYZN + "property int label\n") + "0 0 0 0 0 1 -2\n"),
            "x.ply: vertex 0: label -2 out of range (-1, or a cluster index below 5000000)");
  std::string s = header("binary_little_endian", "element vertex 1\n" + kXYZN + "property uint label\n");
  for (float v : {0.f, 0.f, 0.f, 0.f, 0.f, 1.f}) put(s, v, false);
  put(s, std::uint32_t{3000000000u}, false);
  EXPECT_EQ(error_of(s), "x.ply: vertex 0: label 3000000000 out of range (-1, or a cluster index below 5000000)");
  // A label past the vertex count names a cluster that cannot hold a point (fg-fit allocated 2.5 GB for 30,000,000).
  EXPECT_EQ(error_of(header("ascii", "element vertex 2\n" + kXYZN + "property int label\n") + "0 0 0 0 0 1 0\n1 0 0 0 0 1 30000000\n"),
            "x.ply: vertex 1: label 30000000 out of range (-1, or a cluster index below 5000000)");
}

TEST(PlyMalformed, TruncatedBody) {
  std::string s = le_float_cloud({{0, 0, 0, 0, 0, 1}, {0, 0, 0, 0, 0, 1}, {0, 0, 0, 0, 0, 1}});
  s.resize(s.size() - 1);
  EXPECT_EQ(error_of(s), "x.ply: vertex 2: truncated body (file ends after 2 of 3)");
  // A count far beyond the body is reported, not allocated.
  EXPECT_EQ(error_of(header("binary_little_endian", "element vertex 4000000\n" + kXYZN)),
            "x.ply: vertex 0: truncated body (file ends after 0 of 4000000)");
  EXPECT_EQ(error_of(header("binary_little_endian", "element vertex 4000000000000\n" + kXYZN)),
            "x.ply: element vertex: 4000000000000 vertices, more than the limit of 5000000");
  EXPECT_EQ(error_of(header("ascii", "element vertex 3\n" + kXYZN) + "0 0 0 0 0 1\n0 0 0 0 0 1\n"),
            "x.ply: vertex 2: truncated body (file ends after 2 of 3)");
  // A later element is truncated too (list).
  std::string f = le_float_cloud({{0, 0, 0, 0, 0, 1}});
  f.replace(f.find("end_header"), 0, "element face 1\nproperty list uchar int vertex_indices\n");
  put(f, std::uint8_t{3}, false);
  put(f, std::int32_t{0}, false);
  EXPECT_EQ(error_of(f), "x.ply: face 0: truncated body (file ends after 0 of 1)");
}

TEST(PlyMalformed, TrailingBytes) {
  EXPECT_EQ(error_of(le_float_cloud({{0, 0, 0, 0, 0, 1}}) + "\n"),
            "x.ply: trailing bytes after the last element (1 byte)");
  EXPECT_EQ(error_of(le_float_cloud({{0, 0, 0, 0, 0, 1}}) + "abcd"),
            "x.ply: trailing bytes after the last element (4 bytes)");
  EXPECT_EQ(error_of(header("ascii", "element vertex 1\n" + kXYZN) + "0 0 0 0 0 1\n\n0 0 0 0 0 1\n"),
            "x.ply: line 13: trailing data after the last element");
}

TEST(PlyMalformed, AsciiBadValues) {
  const std::string h = header("ascii", "element vertex 1\n" + kXYZN + "property uchar label\n");
  EXPECT_EQ(error_of(h + "0 0 0 0 0\n"), "x.ply: line 12: vertex 0: too few values");
  EXPECT_EQ(error_of(h + "0 0 0 0 0 1 1 9\n"), "x.ply: line 12: vertex 0: too many values (expected 7, got 8)");
  EXPECT_EQ(error_of(h + "0 0 abc 0 0 1 1\n"), "x.ply: line 12: vertex 0: property z: not a valid float 'abc'");
  EXPECT_EQ(error_of(h + "0 0 0 0 0 1 256\n"), "x.ply: line 12: vertex 0: property label: not a valid uchar '256'");
  EXPECT_EQ(error_of(h + "0 0 0 0 0 1 1.5\n"), "x.ply: line 12: vertex 0: property label: not a valid uchar '1.5'");
}

TEST(Ply, DashIsStdout) {
  const PointCloud c = random_cloud(20, 9, true, false);
  testing::internal::CaptureStdout();
  fg::write_ply("-", c, {PlyEncoding::ascii, PlyScalar::float64});
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_EQ(out.rfind("ply\nformat ascii 1.0\n", 0), 0u);
  EXPECT_EQ(read_str(out).points, c.points);
  // A writer that throws prints nothing.
  PointCloud bad = c;
  bad.labels = {1};
  testing::internal::CaptureStdout();
  EXPECT_THROW(fg::write_ply("-", bad), std::invalid_argument);
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "");
}

// Properties over many broken files: every truncation of a valid file is rejected with an
// InputError, and random byte damage either reads or is rejected with an InputError - never
// another exception or a crash.
TEST(PlyMalformed, EveryTruncationAndRandomDamage) {
  for (auto enc : {PlyEncoding::binary_little_endian, PlyEncoding::binary_big_endian, PlyEncoding::ascii}) {
    const PointCloud c = random_cloud(6, 11, true, true);
    std::ostringstream out(std::ios::binary);
    fg::write_ply(out, c, {enc, PlyScalar::float32});
    const std::string good = out.str();
    for (std::size_t len = 0; len < good.size(); ++len) {
      // Cutting only the final newline of an ASCII file leaves a valid file. Any shorter cut loses
      // a value: the last one is a one-digit label, or "-1" which cut is "-".
      if (enc == PlyEncoding::ascii && len == good.size() - 1) continue;
      EXPECT_THROW(read_str(good.substr(0, len)), InputError) << "length " << len;
    }
    std::mt19937 rng(5);
    for (int trial = 0; trial < 2000; ++trial) {
      std::string bad = good;
      const int flips = 1 + static_cast<int>(rng() % 4);
      for (int f = 0; f < flips; ++f) bad[rng() % bad.size()] = static_cast<char>(rng() & 0xff);
      try {
        read_str(bad, {.require_normals = false});
      } catch (const InputError&) {
      } catch (const std::exception& e) {
        ADD_FAILURE() << "not an InputError: " << e.what();
      }
    }
  }
}

// ASCII labels and face indices are written with std::to_chars into the block buffer: the text is
// the one std::to_string gives (the old writer), checked on random labels (including -1 and large
// values) and faces, built here line by line with std::to_string and format_double.
TEST(Ply, WriterAsciiIntegersMatchToString) {
  std::mt19937_64 rng(91);
  PointCloud c;
  const int n = 3000;
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < n; ++i) {
    c.points.emplace_back(u(rng), u(rng), u(rng));
    c.labels.push_back(i % 7 == 0 ? -1 : (i % 11 == 0 ? 2147483647 : static_cast<int>(rng() % 100000)));
  }
  for (int f = 0; f < 2000; ++f) {
    const int a = static_cast<int>(rng() % n), b = (a + 1 + static_cast<int>(rng() % (n - 1))) % n;
    int d = static_cast<int>(rng() % n);
    while (d == a || d == b) d = (d + 1) % n;
    c.faces.push_back({a, b, d});
  }
  std::ostringstream out;
  fg::write_ply(out, c, {PlyEncoding::ascii, PlyScalar::float64});
  std::string body;
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) body += (k ? " " : "") + fg::format_double(c.points[i][k]);
    body += " " + std::to_string(c.labels[i]) + "\n";
  }
  for (const auto& t : c.faces)
    body += "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) + "\n";
  const std::string text = out.str();
  const std::string marker = "end_header\n";
  ASSERT_NE(text.find(marker), std::string::npos);
  EXPECT_TRUE(text.substr(text.find(marker) + marker.size()) == body);
}

// Counts beyond the work bounds are refused from the header; float overflow is not finite.
TEST(PlyMalformed, WorkBoundsAndFloatOverflow) {
  const std::string h = "ply\nformat ascii 1.0\nelement vertex 100000000000\nproperty float x\nproperty float y\nproperty float z\n";
  EXPECT_EQ(error_of(h + "end_header\n0 0 0\n", {.require_normals = false}),
            "x.ply: element vertex: 100000000000 vertices, more than the limit of 5000000");
  const std::string f = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                        "element face 30000000\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n";
  EXPECT_EQ(error_of(f, {.require_normals = false}), "x.ply: element face: 30000000 faces, more than the limit of 10000000");
  const std::string o = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  EXPECT_EQ(error_of(o + "1e39 0 0\n", {.require_normals = false}), "x.ply: vertex 0: x is not finite (inf)");
  const std::string d = "ply\nformat ascii 1.0\nelement vertex 1\nproperty double x\nproperty double y\nproperty double z\nend_header\n";
  // Past the double range: an overflow keeps its sign, an underflow is 0 (not an error).
  EXPECT_EQ(error_of(o + "0 -1e400 0\n", {.require_normals = false}), "x.ply: vertex 0: y is not finite (-inf)");
  EXPECT_EQ(error_of(o + "0 0 -1e40\n", {.require_normals = false}), "x.ply: vertex 0: z is not finite (-inf)");
  EXPECT_EQ(error_of(d + "0 -1e400 0\n", {.require_normals = false}), "x.ply: vertex 0: y is not finite (-inf)");
  EXPECT_EQ(error_of(d + "0 1e155 0\n", {.require_normals = false}), "x.ply: vertex 0: y = 1e+155 m is outside the range |c| <= 1e+06 m (units?)");
  EXPECT_EQ(error_of(d + "-2e6 0 0\n", {.require_normals = false}), "x.ply: vertex 0: x = -2e+06 m is outside the range |c| <= 1e+06 m (units?)");
  for (const std::string& head : {o, d}) {
    std::istringstream in(head + "1e-400 -1e-400 1e-320\n");
    const fg::PointCloud c = fg::read_ply(in, "x.ply", {.require_normals = false});
    ASSERT_EQ(c.points.size(), 1u);
    EXPECT_EQ(c.points[0].x(), 0.0);
    EXPECT_EQ(c.points[0].y(), 0.0);
    EXPECT_LT(std::abs(c.points[0].z()), 1e-300);
  }
}

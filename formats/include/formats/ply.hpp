// PLY point clouds (formats/README.md "Point cloud: PLY").
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

namespace fg {

// A point cloud in the world (Franka base) frame, metres.
struct PointCloud {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> normals;  // empty, or one unit normal per point
  std::vector<int> labels;               // empty, or one label per point (-1 = unassigned)
  std::vector<std::string> comments;     // PLY `comment` lines, without the keyword
  // Empty, or mesh triangles: indices into points, three distinct, counter-clockwise seen from
  // outside when the writer oriented them (`element face`, after the vertex element).
  std::vector<std::array<int, 3>> faces;

  std::size_t size() const { return points.size(); }
  bool has_normals() const { return !normals.empty(); }
  bool has_labels() const { return !labels.empty(); }
  bool has_faces() const { return !faces.empty(); }
};

inline constexpr std::uint64_t kMaxPlyVertices = 5'000'000;
inline constexpr std::uint64_t kMaxPlyFaces = 10'000'000;
// Largest |x|, |y|, |z| of a cloud point, metres (mesh mode: the mesh loader checks after --scale).
inline constexpr double kMaxPlyCoordinate = 1e6;

enum class PlyEncoding { binary_little_endian, binary_big_endian, ascii };
enum class PlyScalar { float32, float64 };

struct PlyReadOptions {
  bool require_normals = true;  // false: a cloud without nx ny nz is accepted (raw scans)
  bool require_labels = false;  // true: the `label` property must be present
  // true: read a triangle mesh (a mesh file, not a cloud): vertex normals and labels are ignored
  // (neither required nor checked), every face of 3 or more vertices is split into the fan
  // (v0, vi, vi+1), faces of fewer are skipped, repeated indices are kept (the mesh loader drops
  // degenerate triangles); indices must still be in range.
  bool mesh = false;
};

struct PlyWriteOptions {
  PlyEncoding encoding = PlyEncoding::binary_little_endian;
  PlyScalar scalar = PlyScalar::float64;  // doubles by default: positions read back exactly
};

// Reads PLY 1.0 (ascii, binary little/big endian), `element vertex N` with x y z [nx ny nz]
// as float or double in any order, optional int-like `label`; optional `element face` with
// `property list <int type> <int type> vertex_indices` (or vertex_index): triangles only ("face
// I: has M vertices, expected 3"), indices in range ("face I: vertex index J out of range"), no
// repeated index ("face I: repeated vertex index J"); other properties and elements are skipped. Validates: finite coordinates, unit normals (|n| within 1e-4 of 1, else
// "vertex I: normal has length L"), labels -1 or in [0, kMaxPlyVertices), exact body length (truncated body, trailing
// garbage in binary). `name` is used in messages. Throws InputError naming name and element.
// Work bounds: besides formats/io.hpp kMaxInputBytes, at most kMaxPlyVertices vertices
// and kMaxPlyFaces faces ("element vertex: 20000000 vertices, more than the limit of 5000000"),
// checked from the header before anything is allocated; a count larger than the body can hold is
// a truncated file.
PointCloud read_ply(std::istream& in, const std::string& name, const PlyReadOptions& opt = {});
PointCloud read_ply(const std::string& path, const PlyReadOptions& opt = {});

// Writes x y z, then nx ny nz if present, then `int label` if present; comments first; then, if
// faces are present, `element face F` with `property list uchar int vertex_indices` (a file
// without faces is unchanged). Throws std::invalid_argument if normals/labels sizes do not match
// points or a face index is out of range or repeated.
void write_ply(std::ostream& out, const PointCloud& cloud, const PlyWriteOptions& opt = {});
// Atomic (write_atomic); "-" is stdout.
void write_ply(const std::string& path, const PointCloud& cloud, const PlyWriteOptions& opt = {},
               const std::vector<std::string>& inputs = {});

}  // namespace fg

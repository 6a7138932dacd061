// Internal to mesh.cpp: the mesh formats this project reads, told apart by their content, the
// strict readers of the simple ones (STL, PLY, OBJ, OFF) and the checks that the bytes given to
// assimp (glTF, GLB, COLLADA) pass first. Every reader throws InputError naming the file, the line
// or element, and what is wrong; no count is trusted before it is checked against the file's size.
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace fg::mesh_detail {

// One mesh as a file gives it: corner positions (file frame) and triangles indexing them, possibly
// degenerate, possibly repeating positions. Every index is < vertices.size().
struct RawMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<unsigned, 3>> triangles;
};

enum class MeshFormat { stl, ply, obj, off, gltf, glb, collada };

// The format of `bytes` from its signature, agreeing with the extension of `name` (lower case,
// no dot; "" for none or stdin). Refused (InputError): content of any other format (FBX, BVH,
// OpenGEX, AC3D, DirectX .x, 3DS, Blender, ...: "not a mesh format this tool reads"), and a known
// extension whose content is another format.
MeshFormat detect_format(const std::string& bytes, const std::string& name, const std::string& extension);

// Polygons have at most this many corners (OBJ, OFF; PLY has its own reader's limit).
inline constexpr std::size_t kMaxPolygon = 1024;
// OBJ and OFF lines are at most this long.
inline constexpr std::size_t kMaxLine = std::size_t{1} << 20;
// Element nesting of COLLADA XML and of glTF JSON (a real file nests under 20 levels).
inline constexpr int kMaxNesting = 128;

std::vector<RawMesh> read_stl(const std::string& bytes, const std::string& name);
RawMesh read_ply_mesh(const std::string& bytes, const std::string& name);
// OBJ: v (3, 4, 6 or 7 numbers), f (corners i, i/t, i//n, i/t/n; negative = relative), vt, vn, vp
// checked; l, p, g, o, s, usemtl, mtllib and the other grouping and display statements ignored;
// free-form geometry and unknown statements refused. Polygons become fans; `\` joins lines.
RawMesh read_obj(const std::string& bytes, const std::string& name);
// OFF, COFF, NOFF, CNOFF (ASCII): counts on the first line after the keyword, one vertex per line
// (x y z first, then normal or colour values), one face per line (n, then n indices < vertex
// count, then an optional colour). Polygons become fans.
RawMesh read_off(const std::string& bytes, const std::string& name);

// glTF 2.0 JSON and GLB: nesting depth, GLB header and chunk lengths against the file size, JSON
// chunk parsed, version 2, and every buffer, buffer view and accessor a mesh uses within the
// bytes that back it (embedded data URIs and the GLB binary chunk; `dir` is where external
// buffers are looked up, "" for stdin, which refuses them).
void check_gltf(const std::string& bytes, const std::string& name, bool binary, const std::string& dir);
// COLLADA: XML nesting depth, and every count="N" attribute within the file's size.
void check_collada(const std::string& bytes, const std::string& name);

}  // namespace fg::mesh_detail

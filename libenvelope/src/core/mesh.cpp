#include "envelope/core/mesh.hpp"

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <deque>
#include <map>
#include <memory>
#include <numeric>
#include <ostream>
#include <optional>
#include <sstream>
#include <charconv>
#include <string_view>
#include <system_error>
#include <stdexcept>
#include <string>

#include "formats/error.hpp"
#include "formats/io.hpp"
#include "formats/ply.hpp"

namespace fg {


namespace {

std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

bool starts_with_word(const std::string& bytes, const char* word) {
  std::size_t i = 0;
  while (i < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[i]))) ++i;
  return bytes.compare(i, std::strlen(word), word) == 0;
}

// Format hint for ReadFileFromMemory, from content only (stdin has no extension).
std::string sniff_format(const std::string& b) {
  if (b.size() >= 84) {
    std::uint32_t n = 0;
    std::memcpy(&n, b.data() + 80, 4);
    if (84 + 50 * static_cast<std::uint64_t>(n) == b.size()) return "stl";  // binary STL
  }
  if (b.size() >= 4 && std::memcmp(b.data(), "glTF", 4) == 0) return "glb";
  if (starts_with_word(b, "solid")) return "stl";
  if (b.compare(0, 3, "ply") == 0) return "ply";
  if (starts_with_word(b, "OFF") || starts_with_word(b, "COFF") || starts_with_word(b, "NOFF"))
    return "off";
  if (starts_with_word(b, "{") && b.find("\"asset\"") != std::string::npos) return "gltf";
  // OBJ: a line beginning with "v " or "f " within the first few kilobytes.
  const std::string head = b.substr(0, 65536);
  for (std::size_t pos = 0; pos < head.size();) {
    if (head.compare(pos, 2, "v ") == 0 || head.compare(pos, 2, "f ") == 0) return "obj";
    const std::size_t nl = head.find('\n', pos);
    if (nl == std::string::npos) break;
    pos = nl + 1;
  }
  return "";
}

void check_options(const MeshLoadOptions& opt, const std::string& name) {
  if (!std::isfinite(opt.scale) || opt.scale <= 0.0)
    throw InputError(name + ": mesh scale: must be a positive finite number, got " +
                     format_double(opt.scale));
  if (!opt.transform.allFinite())
    throw InputError(name + ": mesh transform: non-finite entry");
  // CONTRACT.md: a rigid transform (rotation, then translation); scaling is `scale`'s job.
  const Eigen::Matrix3d r = opt.transform.topLeftCorner<3, 3>();
  const double off = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (off > 1e-6 || r.determinant() < 0)
    throw InputError(name + ": mesh transform: not rigid (rotation part " +
                     (off > 1e-6 ? "not orthonormal, max |R^T R - I| = " + format_double(off) : std::string("a reflection")) +
                     ")");
  if (opt.transform.row(3) != Eigen::RowVector4d(0, 0, 0, 1))
    throw InputError(name + ": mesh transform: not rigid (last row must be 0 0 0 1)");
}

// One mesh as a file gives it: corner positions (file frame, before --scale/--transform) and
// triangles indexing them, possibly degenerate, possibly repeating positions.
struct RawMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<unsigned, 3>> triangles;
};

// The shared-vertex mesh of one or more raw meshes: vertices are merged by exact position (so
// that STL, one vertex per corner, gets topology) in order of first use, --scale and --transform
// applied; degenerate triangles (repeated or collinear corners) are dropped.
TriangleMesh weld(const std::vector<RawMesh>& parts, const std::string& name, const MeshLoadOptions& opt) {
  TriangleMesh mesh;
  std::map<std::array<double, 3>, int> index;  // ordered: vertex order = first appearance
  std::size_t faces_seen = 0;
  for (const RawMesh& part : parts) {
    std::vector<int> remap(part.vertices.size(), -1);
    for (std::size_t f = 0; f < part.triangles.size(); ++f) {
      ++faces_seen;
      Eigen::Vector3i tri;
      for (int k = 0; k < 3; ++k) {
        const unsigned vi = part.triangles[f][k];
        if (vi >= part.vertices.size())
          throw InputError(name + ": face " + std::to_string(f) + ": vertex index out of range");
        if (remap[vi] < 0) {
          Eigen::Vector4d p;
          p << part.vertices[vi], 1.0;
          if (!p.allFinite())
            throw InputError(name + ": vertex " + std::to_string(vi) + ": non-finite coordinate");
          p.head<3>() *= opt.scale;
          const Eigen::Vector3d w = (opt.transform * p).head<3>();
          const std::array<double, 3> key{w.x(), w.y(), w.z()};
          auto [it, inserted] = index.emplace(key, static_cast<int>(mesh.vertices.size()));
          if (inserted) mesh.vertices.push_back(w);
          remap[vi] = it->second;
        }
        tri[k] = remap[vi];
      }
      if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) continue;
      const Eigen::Vector3d c = (mesh.vertices[tri[1]] - mesh.vertices[tri[0]])
                                    .cross(mesh.vertices[tri[2]] - mesh.vertices[tri[0]]);
      if (c.squaredNorm() == 0.0) continue;  // collinear corners: no area, no normal
      mesh.triangles.push_back(tri);
    }
  }
  if (mesh.triangles.empty())
    throw InputError(name + ": mesh: no triangles" +
                     (faces_seen ? std::string(" (all degenerate)") : std::string()));
  // Drop vertices no triangle uses (possible after dropping degenerate ones).
  std::vector<int> used(mesh.vertices.size(), -1);
  std::vector<Eigen::Vector3d> kept;
  for (auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      if (used[t[k]] < 0) {
        used[t[k]] = static_cast<int>(kept.size());
        kept.push_back(mesh.vertices[t[k]]);
      }
      t[k] = used[t[k]];
    }
  mesh.vertices = std::move(kept);
  return mesh;
}

// An assimp scene's triangles (node transforms already applied: aiProcess_PreTransformVertices);
// points and lines are not surface.
std::vector<RawMesh> raw_meshes(const aiScene* scene) {
  std::vector<RawMesh> parts(scene->mNumMeshes);
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    RawMesh& r = parts[m];
    r.vertices.resize(am->mNumVertices);
    for (unsigned v = 0; v < am->mNumVertices; ++v)
      r.vertices[v] = Eigen::Vector3d(am->mVertices[v].x, am->mVertices[v].y, am->mVertices[v].z);
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices == 3) r.triangles.push_back({face.mIndices[0], face.mIndices[1], face.mIndices[2]});
    }
  }
  return parts;
}

TriangleMesh convert(const aiScene* scene, const std::string& name, const MeshLoadOptions& opt) {
  return weld(raw_meshes(scene), name, opt);
}

std::string lower_extension(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = path.substr(dot + 1);
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

// ---- Formats read by our own strict code, before any third-party loader sees the bytes --------
// (issue 15: assimp crashed or hung on truncated PLY meshes and huge face counts). Every count is
// checked against the file's size before anything is allocated.

bool is_binary_stl(const std::string& b) {
  if (b.size() < 84) return false;
  std::uint32_t n = 0;
  std::memcpy(&n, b.data() + 80, 4);
  return 84 + 50 * static_cast<std::uint64_t>(n) == b.size();
}

// 80-byte header, uint32 count, then per triangle 12 floats (normal, 3 corners) and 2 bytes.
RawMesh read_binary_stl(const std::string& b) {
  std::uint32_t n = 0;
  std::memcpy(&n, b.data() + 80, 4);
  RawMesh r;
  r.vertices.reserve(3 * std::size_t(n));
  r.triangles.reserve(n);
  for (std::uint32_t t = 0; t < n; ++t) {
    const char* rec = b.data() + 84 + 50 * std::size_t(t);
    for (int k = 0; k < 3; ++k) {
      float xyz[3];
      std::memcpy(xyz, rec + 12 + 12 * k, 12);
      r.vertices.emplace_back(xyz[0], xyz[1], xyz[2]);
    }
    r.triangles.push_back({3 * t, 3 * t + 1, 3 * t + 2});
  }
  return r;
}

bool looks_binary(const std::string& b) {
  const std::size_t n = std::min<std::size_t>(b.size(), 4096);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(b[i]);
    if (c == 0 || (c < 32 && c != '\t' && c != '\n' && c != '\r' && c != '\f' && c != '\v')) return true;
  }
  return false;
}

// ASCII STL: solid [name] (facet normal x y z / outer loop / vertex x y z (3 times) / endloop /
// endfacet)* endsolid [name], one or more solids; each solid is one part.
std::vector<RawMesh> read_ascii_stl(const std::string& b, const std::string& name) {
  std::vector<RawMesh> parts;
  std::size_t pos = 0, line = 0;
  std::vector<std::string_view> tok;
  auto next = [&]() -> bool {  // next non-blank line into tok
    while (pos < b.size()) {
      std::size_t nl = b.find('\n', pos);
      if (nl == std::string::npos) nl = b.size();
      const std::string_view l(b.data() + pos, nl - pos);
      pos = nl + 1;
      ++line;
      tok.clear();
      for (std::size_t i = 0; i < l.size();) {
        while (i < l.size() && std::isspace(static_cast<unsigned char>(l[i]))) ++i;
        std::size_t j = i;
        while (j < l.size() && !std::isspace(static_cast<unsigned char>(l[j]))) ++j;
        if (j > i) tok.push_back(l.substr(i, j - i));
        i = j;
      }
      if (!tok.empty()) return true;
    }
    return false;
  };
  auto fail = [&](const std::string& what) -> void {
    throw InputError(name + ": line " + std::to_string(line) + ": " + printable(what));
  };
  auto expect = [&](std::initializer_list<const char*> words, const char* what) {
    if (!next()) throw InputError(name + ": ascii STL ends early: expected '" + what + "'");
    if (tok.size() < words.size()) fail(std::string("expected '") + what + "'");
    std::size_t k = 0;
    for (const char* w : words)
      if (tok[k++] != w) fail(std::string("expected '") + what + "', got '" + std::string(tok[0]) + "'");
  };
  auto number = [&](std::string_view t) {
    float v = 0;
    const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec == std::errc::result_out_of_range && ptr == t.data() + t.size())
      fail("'" + std::string(t) + "' is outside the float range of STL");
    if (ec != std::errc() || ptr != t.data() + t.size()) fail("not a number '" + std::string(t) + "'");
    return v;
  };
  while (next()) {
    if (tok[0] != "solid") fail("expected 'solid', got '" + std::string(tok[0]) + "'");
    RawMesh& r = parts.emplace_back();
    while (true) {
      if (!next()) throw InputError(name + ": ascii STL ends early: expected 'endsolid'");
      if (tok[0] == "endsolid") break;
      if (tok[0] != "facet") fail("expected 'facet' or 'endsolid', got '" + std::string(tok[0]) + "'");
      expect({"outer", "loop"}, "outer loop");
      for (int k = 0; k < 3; ++k) {
        expect({"vertex"}, "vertex x y z");
        if (tok.size() != 4) fail("expected 'vertex x y z'");
        r.vertices.emplace_back(number(tok[1]), number(tok[2]), number(tok[3]));
      }
      const auto v0 = static_cast<unsigned>(r.vertices.size() - 3);
      r.triangles.push_back({v0, v0 + 1, v0 + 2});
      expect({"endloop"}, "endloop");
      expect({"endfacet"}, "endfacet");
    }
  }
  return parts;
}

RawMesh read_ply_mesh(const std::string& b, const std::string& name) {
  std::istringstream in(b);
  PlyReadOptions po;
  po.mesh = true;
  const PointCloud c = read_ply(in, name, po);
  RawMesh r;
  r.vertices = c.points;
  r.triangles.reserve(c.faces.size());
  for (const auto& f : c.faces)
    r.triangles.push_back({unsigned(f[0]), unsigned(f[1]), unsigned(f[2])});
  return r;
}

// What assimp is given is checked first: its OBJ loader hangs on very long lines and triangulates
// a polygon in quadratic time, so no line may be longer than kMaxLine and no face may have more
// than kMaxPolygon corners (documented in formats/README.md, "Meshes").
constexpr std::size_t kMaxLine = 1 << 20;
constexpr std::size_t kMaxPolygon = 1024;

void check_for_assimp(const std::string& b, const std::string& name) {
  std::size_t line = 0;
  for (std::size_t pos = 0; pos < b.size();) {
    std::size_t nl = b.find('\n', pos);
    if (nl == std::string::npos) nl = b.size();
    ++line;
    if (nl - pos > kMaxLine)
      throw InputError(name + ": line " + std::to_string(line) + ": longer than " + std::to_string(kMaxLine) +
                       " bytes (not a mesh file this tool reads)");
    if (b.compare(pos, 2, "f ") == 0) {
      std::size_t corners = 0;
      for (std::size_t i = pos + 1; i < nl; ++i)
        if (!std::isspace(static_cast<unsigned char>(b[i])) && std::isspace(static_cast<unsigned char>(b[i - 1])))
          ++corners;
      if (corners > kMaxPolygon)
        throw InputError(name + ": line " + std::to_string(line) + ": face with " + std::to_string(corners) +
                         " corners (at most " + std::to_string(kMaxPolygon) + ")");
    }
    pos = nl + 1;
  }
}

// STL and PLY by our own readers; nullopt: another format, for assimp.
std::optional<std::vector<RawMesh>> read_own_format(const std::string& b, const std::string& name,
                                                    const std::string& extension) {
  // A name's extension and its content agree (issue 15: an STL named .ply was read silently).
  const bool ply_magic = b.compare(0, 3, "ply") == 0;
  if (extension == "ply" && !ply_magic) throw InputError(name + ": not a PLY file (missing 'ply' magic)");
  if (extension == "stl" && ply_magic) throw InputError(name + ": not a valid STL file: a PLY file named .stl");
  if (is_binary_stl(b)) return std::vector<RawMesh>{read_binary_stl(b)};
  if (ply_magic) return std::vector<RawMesh>{read_ply_mesh(b, name)};
  const bool stl_ext = extension == "stl";
  if (starts_with_word(b, "solid") && !looks_binary(b)) return read_ascii_stl(b, name);
  if (stl_ext || starts_with_word(b, "solid")) {
    std::uint32_t n = 0;
    if (b.size() >= 84) std::memcpy(&n, b.data() + 80, 4);
    throw InputError(name + ": not a valid STL file: " +
                     (b.size() < 84 ? "shorter than a binary STL header (84 bytes)"
                                    : "binary STL of " + std::to_string(n) + " triangles must have " +
                                          std::to_string(84 + 50 * std::uint64_t(n)) + " bytes, file has " +
                                          std::to_string(b.size())));
  }
  return std::nullopt;
}

constexpr unsigned kImportFlags =
    aiProcess_Triangulate | aiProcess_PreTransformVertices | aiProcess_SortByPType;

TriangleMesh import(Assimp::Importer& imp, const aiScene* scene, const std::string& name,
                    const MeshLoadOptions& opt) {
  if (!scene || !scene->mRootNode) {
    std::string why = one_line(imp.GetErrorString());
    if (why.find("No output meshes") != std::string::npos ||
        why.find("no meshes") != std::string::npos)
      throw InputError(name + ": mesh: no triangles");
    throw InputError(name + ": not a readable mesh" + (why.empty() ? "" : ": " + why));
  }
  return convert(scene, name, opt);
}

}  // namespace

TriangleMesh load_mesh_from_memory(const std::string& bytes, const std::string& name,
                                   const MeshLoadOptions& opt) {
  check_options(opt, name);
  if (bytes.empty()) throw InputError(name + ": empty file");
  if (auto own = read_own_format(bytes, name, lower_extension(name))) return weld(*own, name, opt);
  check_for_assimp(bytes, name);
  Assimp::Importer imp;
  const std::string hint = sniff_format(bytes);
  const aiScene* scene = imp.ReadFileFromMemory(bytes.data(), bytes.size(), kImportFlags,
                                                hint.c_str());
  return import(imp, scene, name, opt);
}

TriangleMesh read_mesh_without_assimp(const std::string& bytes, const std::string& name,
                                      const MeshLoadOptions& opt) {
  check_options(opt, name);
  if (bytes.empty()) throw InputError(name + ": empty file");
  if (auto own = read_own_format(bytes, name, lower_extension(name))) return weld(*own, name, opt);
  check_for_assimp(bytes, name);
  return {};
}

TriangleMesh load_mesh(const std::string& path, const MeshLoadOptions& opt) {
  const std::string name = display_name(path);
  check_options(opt, name);
  const std::string bytes = read_all(path);  // also reports missing files and directories
  if (bytes.empty()) throw InputError(name + ": empty file");
  if (path.empty() || path == "-") return load_mesh_from_memory(bytes, name, opt);
  if (auto own = read_own_format(bytes, name, lower_extension(path))) return weld(*own, name, opt);
  check_for_assimp(bytes, name);
  // From the file itself, so that formats with side files (OBJ materials, glTF buffers) work.
  Assimp::Importer imp;
  const aiScene* scene = imp.ReadFile(path, kImportFlags);
  if (!scene) {  // unknown extension: retry by content
    const std::string hint = sniff_format(bytes);
    if (!hint.empty()) {
      Assimp::Importer imp2;
      const aiScene* s2 =
          imp2.ReadFileFromMemory(bytes.data(), bytes.size(), kImportFlags, hint.c_str());
      if (s2) return import(imp2, s2, name, opt);
    }
  }
  return import(imp, scene, name, opt);
}

namespace {


// OBJ is written directly: shortest round-trip numbers, no material side file.
void write_obj(std::ostream& out, const TriangleMesh& mesh) {
  out << "# fghocbf mesh\n";
  for (const auto& v : mesh.vertices)
    out << "v " << format_double(v.x()) << ' ' << format_double(v.y()) << ' '
        << format_double(v.z()) << '\n';
  for (const auto& t : mesh.triangles)
    out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
}

std::string export_blob(const TriangleMesh& mesh, const std::string& format) {
  aiScene scene;
  scene.mRootNode = new aiNode();
  scene.mRootNode->mNumMeshes = 1;
  scene.mRootNode->mMeshes = new unsigned[1]{0};
  scene.mNumMaterials = 1;
  scene.mMaterials = new aiMaterial*[1]{new aiMaterial()};
  scene.mNumMeshes = 1;
  scene.mMeshes = new aiMesh*[1]{new aiMesh()};
  aiMesh* am = scene.mMeshes[0];
  am->mMaterialIndex = 0;
  am->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  am->mNumVertices = static_cast<unsigned>(mesh.vertices.size());
  am->mVertices = new aiVector3D[am->mNumVertices];
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const auto& v = mesh.vertices[i];
    am->mVertices[i] = aiVector3D(static_cast<ai_real>(v.x()), static_cast<ai_real>(v.y()),
                                  static_cast<ai_real>(v.z()));
  }
  am->mNumFaces = static_cast<unsigned>(mesh.triangles.size());
  am->mFaces = new aiFace[am->mNumFaces];
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    aiFace& face = am->mFaces[f];
    face.mNumIndices = 3;
    face.mIndices = new unsigned[3];
    for (int k = 0; k < 3; ++k) face.mIndices[k] = static_cast<unsigned>(mesh.triangles[f][k]);
  }
  Assimp::Exporter exp;
  const aiExportDataBlob* blob = exp.ExportToBlob(&scene, format);
  if (!blob) throw std::invalid_argument("save_mesh: export as '" + format + "' failed: " +
                                         one_line(exp.GetErrorString()));
  return std::string(static_cast<const char*>(blob->data), blob->size);
}

}  // namespace

std::function<void(std::ostream&)> mesh_writer(const TriangleMesh& mesh, const std::string& path,
                                               const std::string& format) {
  std::string id = format;
  if (id.empty()) {
    const std::string e = lower_extension(path);
    if (e == "stl") id = "stlb";
    else if (e == "obj") id = "obj";
    else if (e == "ply") id = "plyb";
    else if (e == "glb") id = "glb2";
    else
      throw std::invalid_argument("save_mesh: " + display_name(path) +
                                  ": cannot tell the format from the extension (use .stl, .obj, "
                                  ".ply, .glb or give a format)");
  }
  if (mesh.triangles.empty()) throw std::invalid_argument("save_mesh: mesh has no triangles");
  if (id == "obj") return [&mesh](std::ostream& out) { write_obj(out, mesh); };
  auto bytes = std::make_shared<const std::string>(export_blob(mesh, id));
  return [bytes](std::ostream& out) { out.write(bytes->data(), static_cast<std::streamsize>(bytes->size())); };
}

void save_mesh(const TriangleMesh& mesh, const std::string& path, const std::string& format,
               const std::vector<std::string>& inputs) {
  write_atomic(path, mesh_writer(mesh, path, format), inputs);
}

}  // namespace fg

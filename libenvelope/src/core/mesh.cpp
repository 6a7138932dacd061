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
#include <filesystem>
#include <map>
#include <memory>
#include <limits>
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
#include "mesh_readers.hpp"

namespace fg {


namespace {

std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

void check_options(const MeshLoadOptions& opt, const std::string& name) {
  if (!std::isfinite(opt.scale) || opt.scale <= 0.0)
    throw InputError(name + ": mesh scale: must be a positive finite number, got " +
                     format_double(opt.scale));
  if (!opt.transform.allFinite())
    throw InputError(name + ": mesh transform: non-finite entry");
  // formats/README.md: a rigid transform (rotation, then translation); scaling is `scale`'s job.
  const Eigen::Matrix3d r = opt.transform.topLeftCorner<3, 3>();
  const double off = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (off > 1e-6 || r.determinant() < 0)
    throw InputError(name + ": mesh transform: not rigid (rotation part " +
                     (off > 1e-6 ? "not orthonormal, max |R^T R - I| = " + format_double(off) : std::string("a reflection")) +
                     ")");
  if (opt.transform.row(3) != Eigen::RowVector4d(0, 0, 0, 1))
    throw InputError(name + ": mesh transform: not rigid (last row must be 0 0 0 1)");
}

using mesh_detail::MeshFormat;
using mesh_detail::RawMesh;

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
          if (w.cwiseAbs().maxCoeff() > kMaxMeshCoordinate)
            throw InputError(name + ": vertex " + std::to_string(vi) + ": coordinate " +
                             format_double(w.cwiseAbs().maxCoeff()) + " m is outside the range |c| <= " +
                             format_double(kMaxMeshCoordinate) + " m (units? see --scale)");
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

constexpr unsigned kImportFlags = aiProcess_Triangulate | aiProcess_PreTransformVertices |
                                   aiProcess_SortByPType | aiProcess_ValidateDataStructure;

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

// Reads the bytes by the project's own reader of their format, or (glTF, GLB, COLLADA) checks them
// and, when `use_assimp`, gives them to assimp: from `path` when it is a file whose extension names
// the format (side files: glTF buffers), else from memory.
TriangleMesh load(const std::string& bytes, const std::string& name, const std::string& ext,
                  const std::string& path, const MeshLoadOptions& opt, bool use_assimp) {
  check_options(opt, name);
  if (bytes.empty()) throw InputError(name + ": empty file");
  const MeshFormat format = mesh_detail::detect_format(bytes, name, ext);
  const char* hint = "";
  switch (format) {
    case MeshFormat::stl: return weld(mesh_detail::read_stl(bytes, name), name, opt);
    case MeshFormat::ply: return weld({mesh_detail::read_ply_mesh(bytes, name)}, name, opt);
    case MeshFormat::obj: return weld({mesh_detail::read_obj(bytes, name)}, name, opt);
    case MeshFormat::off: return weld({mesh_detail::read_off(bytes, name)}, name, opt);
    case MeshFormat::gltf:
    case MeshFormat::glb: {
      std::string dir;
      if (!path.empty()) {
        std::error_code ec;
        dir = std::filesystem::absolute(path, ec).parent_path().string();
      }
      mesh_detail::check_gltf(bytes, name, format == MeshFormat::glb, dir);
      hint = format == MeshFormat::glb ? "glb" : "gltf";
      break;
    }
    case MeshFormat::collada:
      mesh_detail::check_collada(bytes, name);
      hint = "dae";
      break;
  }
  if (!use_assimp) return {};
  Assimp::Importer imp;
  const aiScene* scene = !path.empty() && ext == hint
                             ? imp.ReadFile(path, kImportFlags)
                             : imp.ReadFileFromMemory(bytes.data(), bytes.size(), kImportFlags, hint);
  return import(imp, scene, name, opt);
}

}  // namespace

TriangleMesh load_mesh_from_memory(const std::string& bytes, const std::string& name,
                                   const MeshLoadOptions& opt) {
  return load(bytes, name, lower_extension(name), "", opt, true);
}

TriangleMesh read_mesh_without_assimp(const std::string& bytes, const std::string& name,
                                      const MeshLoadOptions& opt) {
  return load(bytes, name, lower_extension(name), "", opt, false);
}

TriangleMesh load_mesh(const std::string& path, const MeshLoadOptions& opt) {
  const std::string name = display_name(path);
  check_options(opt, name);
  const std::string bytes = read_all(path);  // also reports missing files and directories
  const bool stdio = path.empty() || path == "-";
  return load(bytes, name, stdio ? std::string() : lower_extension(path), stdio ? std::string() : path, opt, true);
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

// glTF 2.0 in one file: float positions and uint32 indices in one buffer, as a base64 data URI.
void write_gltf(std::ostream& out, const TriangleMesh& mesh) {
  std::string bin;
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max()), hi = -lo;
  for (const auto& v : mesh.vertices) {
    const Eigen::Vector3f f = v.cast<float>();
    lo = lo.cwiseMin(f);
    hi = hi.cwiseMax(f);
    bin.append(reinterpret_cast<const char*>(f.data()), 12);
  }
  const std::size_t index_offset = bin.size();
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const auto i = static_cast<std::uint32_t>(t[k]);
      bin.append(reinterpret_cast<const char*>(&i), 4);
    }
  static const char* b64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string data;
  data.reserve((bin.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bin.size(); i += 3) {
    std::uint32_t w = static_cast<unsigned char>(bin[i]) << 16;
    if (i + 1 < bin.size()) w |= static_cast<unsigned char>(bin[i + 1]) << 8;
    if (i + 2 < bin.size()) w |= static_cast<unsigned char>(bin[i + 2]);
    data += b64[(w >> 18) & 63];
    data += b64[(w >> 12) & 63];
    data += i + 1 < bin.size() ? b64[(w >> 6) & 63] : '=';
    data += i + 2 < bin.size() ? b64[w & 63] : '=';
  }
  auto vec = [](const Eigen::Vector3f& v) {
    return "[" + format_double(v.x()) + "," + format_double(v.y()) + "," + format_double(v.z()) + "]";
  };
  out << "{\"asset\":{\"version\":\"2.0\",\"generator\":\"fghocbf\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],"
      << "\"nodes\":[{\"mesh\":0}],\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1,\"mode\":4}]}],"
      << "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":" << mesh.vertices.size()
      << ",\"type\":\"VEC3\",\"min\":" << vec(lo) << ",\"max\":" << vec(hi) << "},"
      << "{\"bufferView\":1,\"componentType\":5125,\"count\":" << 3 * mesh.triangles.size() << ",\"type\":\"SCALAR\"}],"
      << "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":" << index_offset << ",\"target\":34962},"
      << "{\"buffer\":0,\"byteOffset\":" << index_offset << ",\"byteLength\":" << bin.size() - index_offset
      << ",\"target\":34963}],\"buffers\":[{\"byteLength\":" << bin.size()
      << ",\"uri\":\"data:application/octet-stream;base64," << data << "\"}]}\n";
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

void check_saved_triangles(double triangles, const std::string& what) {
  if (!(triangles <= static_cast<double>(kMaxSavedTriangles)))
    throw InputError(what + ": " + format_double(triangles) + " triangles, more than the limit of " +
                     std::to_string(kMaxSavedTriangles) + " of a written mesh");
}

std::function<void(std::ostream&)> mesh_writer(const TriangleMesh& mesh, const std::string& path,
                                               const std::string& format) {
  check_saved_triangles(static_cast<double>(mesh.triangles.size()), "save_mesh: " + display_name(path));
  std::string id = format;
  if (id.empty()) {
    const std::string e = lower_extension(path);
    if (e == "stl") id = "stlb";
    else if (e == "obj") id = "obj";
    else if (e == "ply") id = "plyb";
    else if (e == "glb") id = "glb2";
    else if (e == "gltf") id = "gltf";
    else
      throw std::invalid_argument("save_mesh: " + display_name(path) +
                                  ": cannot tell the format from the extension (use .stl, .obj, "
                                  ".ply, .gltf, .glb or give a format)");
  }
  if (mesh.triangles.empty()) throw std::invalid_argument("save_mesh: mesh has no triangles");
  if (id == "obj") return [&mesh](std::ostream& out) { write_obj(out, mesh); };
  if (id == "gltf") return [&mesh](std::ostream& out) { write_gltf(out, mesh); };
  auto bytes = std::make_shared<const std::string>(export_blob(mesh, id));
  return [bytes](std::ostream& out) { out.write(bytes->data(), static_cast<std::streamsize>(bytes->size())); };
}

void save_mesh(const TriangleMesh& mesh, const std::string& path, const std::string& format,
               const std::vector<std::string>& inputs) {
  write_atomic(path, mesh_writer(mesh, path, format), inputs);
}

}  // namespace fg

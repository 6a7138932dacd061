#include "envelope/mesh.hpp"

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
#include <stdexcept>
#include <string>

#include "formats/error.hpp"
#include "formats/io.hpp"

namespace fg {

Eigen::Vector3d TriangleMesh::normal(std::size_t t) const {
  const Eigen::Vector3i& f = triangles[t];
  const Eigen::Vector3d c = (vertices[f[1]] - vertices[f[0]]).cross(vertices[f[2]] - vertices[f[0]]);
  const double n = c.norm();
  return n > 0.0 ? Eigen::Vector3d(c / n) : Eigen::Vector3d::Zero();
}

double TriangleMesh::area(std::size_t t) const {
  const Eigen::Vector3i& f = triangles[t];
  return 0.5 * (vertices[f[1]] - vertices[f[0]]).cross(vertices[f[2]] - vertices[f[0]]).norm();
}

double TriangleMesh::total_area() const {
  double s = 0.0;
  for (std::size_t t = 0; t < triangles.size(); ++t) s += area(t);
  return s;
}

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
    throw InputError(name + ": --scale: must be a positive finite number, got " +
                     format_double(opt.scale));
  if (!opt.transform.allFinite())
    throw InputError(name + ": --transform: non-finite entry");
}

// Converts an assimp scene to a shared-vertex mesh: node transforms are already applied
// (aiProcess_PreTransformVertices); vertices are merged by exact position so that STL
// (one vertex per corner) gets topology; degenerate triangles are dropped.
TriangleMesh convert(const aiScene* scene, const std::string& name, const MeshLoadOptions& opt) {
  TriangleMesh mesh;
  std::map<std::array<double, 3>, int> index;  // ordered: vertex order = first appearance
  std::size_t faces_seen = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    std::vector<int> remap(am->mNumVertices, -1);
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines are not surface
      ++faces_seen;
      Eigen::Vector3i tri;
      for (int k = 0; k < 3; ++k) {
        const unsigned vi = face.mIndices[k];
        if (vi >= am->mNumVertices)
          throw InputError(name + ": face " + std::to_string(f) + ": vertex index out of range");
        if (remap[vi] < 0) {
          const aiVector3D& v = am->mVertices[vi];
          Eigen::Vector4d p(v.x, v.y, v.z, 1.0);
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
  Assimp::Importer imp;
  const std::string hint = sniff_format(bytes);
  const aiScene* scene = imp.ReadFileFromMemory(bytes.data(), bytes.size(), kImportFlags,
                                                hint.c_str());
  return import(imp, scene, name, opt);
}

TriangleMesh load_mesh(const std::string& path, const MeshLoadOptions& opt) {
  const std::string name = display_name(path);
  check_options(opt, name);
  const std::string bytes = read_all(path);  // also reports missing files and directories
  if (bytes.empty()) throw InputError(name + ": empty file");
  if (path.empty() || path == "-") return load_mesh_from_memory(bytes, name, opt);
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

std::string lower_extension(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = path.substr(dot + 1);
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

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

namespace {

// One record per directed triangle edge, sorted by undirected key: equal keys are adjacent.
struct EdgeUse {
  std::uint64_t key;
  std::uint32_t tri;
  bool forward;  // traversed from the smaller to the larger vertex index
};

std::vector<EdgeUse> edge_uses(const TriangleMesh& mesh) {
  std::vector<EdgeUse> e;
  e.reserve(mesh.triangles.size() * 3);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const auto a = static_cast<std::uint32_t>(mesh.triangles[t][k]);
      const auto b = static_cast<std::uint32_t>(mesh.triangles[t][(k + 1) % 3]);
      const std::uint64_t key =
          (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
      e.push_back({key, static_cast<std::uint32_t>(t), a < b});
    }
  std::sort(e.begin(), e.end(), [](const EdgeUse& x, const EdgeUse& y) {
    return x.key != y.key ? x.key < y.key : x.tri < y.tri;
  });
  return e;
}

struct UnionFind {
  std::vector<std::uint32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace

MeshTopology mesh_topology(const TriangleMesh& mesh) {
  MeshTopology topo;
  const std::vector<EdgeUse> e = edge_uses(mesh);
  UnionFind uf(mesh.triangles.size());
  for (std::size_t i = 0; i < e.size();) {
    std::size_t j = i;
    while (j < e.size() && e[j].key == e[i].key) ++j;
    const std::size_t uses = j - i;
    if (uses == 1) ++topo.boundary_edges;
    else if (uses > 2) ++topo.nonmanifold_edges;
    else if (e[i].forward == e[i + 1].forward) ++topo.inconsistent_edges;
    const std::uint32_t t0 = e[i].tri;
    for (auto it = e.begin() + static_cast<std::ptrdiff_t>(i) + 1; it != e.begin() + static_cast<std::ptrdiff_t>(j); ++it)
      uf.unite(t0, it->tri);
    i = j;
  }
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t)
    if (uf.find(t) == t) ++topo.components;
  return topo;
}

namespace {

// Divergence theorem about a reference point (reduces cancellation far from the origin).
double signed_volume_of(const TriangleMesh& mesh, const std::vector<std::uint32_t>& tris,
                        const Eigen::Vector3d& ref) {
  double v = 0.0;
  for (std::uint32_t t : tris) {
    const Eigen::Vector3i& f = mesh.triangles[t];
    v += (mesh.vertices[f[0]] - ref)
             .dot((mesh.vertices[f[1]] - ref).cross(mesh.vertices[f[2]] - ref));
  }
  return v / 6.0;
}

Eigen::Vector3d vertex_mean(const TriangleMesh& mesh) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& v : mesh.vertices) c += v;
  return mesh.vertices.empty() ? c : Eigen::Vector3d(c / static_cast<double>(mesh.vertices.size()));
}

}  // namespace

double signed_volume(const TriangleMesh& mesh) {
  std::vector<std::uint32_t> all(mesh.triangles.size());
  std::iota(all.begin(), all.end(), 0u);
  return signed_volume_of(mesh, all, vertex_mean(mesh));
}

std::size_t orient_outward(TriangleMesh& mesh) {
  const std::size_t nt = mesh.triangles.size();
  const std::vector<EdgeUse> e = edge_uses(mesh);
  // Neighbours across manifold edges; `same` when both traverse the edge the same way.
  struct Link {
    std::uint32_t other;
    bool same;
  };
  std::vector<std::vector<Link>> links(nt);
  std::vector<char> open(nt, 0);  // touches a boundary or non-manifold edge
  for (std::size_t i = 0; i < e.size();) {
    std::size_t j = i;
    while (j < e.size() && e[j].key == e[i].key) ++j;
    if (j - i == 2) {
      const bool same = e[i].forward == e[i + 1].forward;
      links[e[i].tri].push_back({e[i + 1].tri, same});
      links[e[i + 1].tri].push_back({e[i].tri, same});
    } else {
      for (std::size_t k = i; k < j; ++k) open[e[k].tri] = 1;
    }
    i = j;
  }
  std::vector<char> flip(nt, 0), seen(nt, 0);
  std::size_t flipped = 0;
  const Eigen::Vector3d ref = vertex_mean(mesh);
  for (std::uint32_t seed = 0; seed < nt; ++seed) {
    if (seen[seed]) continue;
    std::vector<std::uint32_t> comp;
    std::deque<std::uint32_t> queue{seed};
    seen[seed] = 1;
    bool closed = true;
    while (!queue.empty()) {
      const std::uint32_t t = queue.front();
      queue.pop_front();
      comp.push_back(t);
      if (open[t]) closed = false;
      for (const Link& l : links[t]) {
        if (seen[l.other]) continue;
        seen[l.other] = 1;
        flip[l.other] = static_cast<char>(flip[t] ^ (l.same ? 1 : 0));
        queue.push_back(l.other);
      }
    }
    if (!closed) {
      for (std::uint32_t t : comp) flip[t] = 0;  // open: keep the file's winding
      continue;
    }
    for (std::uint32_t t : comp)
      if (flip[t]) std::swap(mesh.triangles[t][1], mesh.triangles[t][2]);
    if (signed_volume_of(mesh, comp, ref) < 0.0) {
      for (std::uint32_t t : comp) {
        std::swap(mesh.triangles[t][1], mesh.triangles[t][2]);
        flip[t] ^= 1;
      }
    }
    for (std::uint32_t t : comp) flipped += flip[t] ? 1 : 0;
  }
  return flipped;
}

}  // namespace fg

#include "envelope/sample/mesh_cloud.hpp"

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <unordered_map>

#include "envelope/sample/sample_surface.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"
#include "formats/ply_metadata.hpp"

namespace fg {

namespace {

using Tri = std::array<int, 3>;

std::uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

// One midpoint pass; returns false when no edge is longer than L.
bool subdivide_pass(std::vector<Eigen::Vector3d>& V, std::vector<Tri>& T, double L) {
  std::unordered_map<std::uint64_t, int> id;
  std::vector<char> marked;
  std::vector<std::array<int, 3>> tri_edges(T.size());
  for (std::size_t t = 0; t < T.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = T[t][k], b = T[t][(k + 1) % 3];
      const auto [it, fresh] = id.emplace(edge_key(a, b), static_cast<int>(marked.size()));
      if (fresh) marked.push_back((V[std::min(a, b)] - V[std::max(a, b)]).norm() > L);
      tri_edges[t][k] = it->second;
    }
  bool any = false;
  for (char m : marked) any = any || m;
  if (!any) return false;
  // Closure: a triangle with two long edges is split into four (its third edge too).
  for (bool changed = true; changed;) {
    changed = false;
    for (const auto& e : tri_edges) {
      const int cnt = marked[e[0]] + marked[e[1]] + marked[e[2]];
      if (cnt == 2) {
        for (int k = 0; k < 3; ++k) marked[e[k]] = 1;
        changed = true;
      }
    }
  }
  std::vector<int> mid(marked.size(), -1);
  auto midpoint = [&](int edge, int a, int b) {
    if (mid[edge] < 0) {
      if (a > b) std::swap(a, b);  // the same bits from both triangles of the edge
      mid[edge] = static_cast<int>(V.size());
      V.push_back(0.5 * (V[a] + V[b]));
    }
    return mid[edge];
  };
  std::vector<Tri> out;
  out.reserve(T.size() * 2);
  for (std::size_t t = 0; t < T.size(); ++t) {
    const Tri& v = T[t];
    const auto& e = tri_edges[t];
    const int cnt = marked[e[0]] + marked[e[1]] + marked[e[2]];
    if (cnt == 0) {
      out.push_back(v);
    } else if (cnt == 3) {
      const int m01 = midpoint(e[0], v[0], v[1]), m12 = midpoint(e[1], v[1], v[2]), m20 = midpoint(e[2], v[2], v[0]);
      out.push_back({v[0], m01, m20});
      out.push_back({m01, v[1], m12});
      out.push_back({m20, m12, v[2]});
      out.push_back({m01, m12, m20});
    } else {  // one long edge v[i] -> v[j]: bisect through the opposite corner v[k]
      const int i = marked[e[0]] ? 0 : marked[e[1]] ? 1 : 2, j = (i + 1) % 3, k = (i + 2) % 3;
      const int m = midpoint(e[i], v[i], v[j]);
      out.push_back({v[i], m, v[k]});
      out.push_back({m, v[j], v[k]});
    }
  }
  T = std::move(out);
  return true;
}

// The split length: max_edge, or max_edge_fraction x the bounding-box diagonal of the
// triangles' corners (checked arguments).
double split_length(const TriangleMesh& mesh, const MeshCloudOptions& opt) {
  if (!(opt.max_edge >= 0.0) || !std::isfinite(opt.max_edge))
    throw std::invalid_argument("mesh_cloud: max_edge must be >= 0 (0 = no splitting), got " +
                                format_double(opt.max_edge));
  if (!(opt.max_edge_fraction >= 0.0) || !std::isfinite(opt.max_edge_fraction) ||
      (opt.max_edge_fraction > 0.0 && opt.max_edge > 0.0))
    throw std::invalid_argument("mesh_cloud: max_edge_fraction must be >= 0, and 0 when max_edge is given, got " +
                                format_double(opt.max_edge_fraction));
  if (opt.max_edge_fraction == 0.0 || mesh.triangles.empty()) return opt.max_edge;
  Eigen::Vector3d lo = mesh.vertices[mesh.triangles[0][0]], hi = lo;
  for (const auto& t : mesh.triangles)
    for (int v : t) lo = lo.cwiseMin(mesh.vertices[v]), hi = hi.cwiseMax(mesh.vertices[v]);
  return opt.max_edge_fraction * (hi - lo).norm();
}

}  // namespace

MeshCloudResult mesh_cloud(const TriangleMesh& mesh, const MeshCloudOptions& opt_in) {
  MeshCloudOptions opt = opt_in;
  opt.max_edge = split_length(mesh, opt_in);
  MeshCloudResult res;
  res.input_triangles = mesh.num_triangles();
  // Weld by exact position; drop triangles that become degenerate (repeated index or zero area).
  TriangleMesh m;
  std::map<std::array<double, 3>, int> weld;
  std::vector<int> remap(mesh.num_vertices(), -1);
  for (const auto& tri : mesh.triangles) {
    Tri t{};
    for (int k = 0; k < 3; ++k) {
      const int src = tri[k];
      if (src < 0 || static_cast<std::size_t>(src) >= mesh.num_vertices())
        throw std::invalid_argument("mesh_cloud: triangle index out of range");
      if (remap[src] < 0) {
        const Eigen::Vector3d& p = mesh.vertices[src];
        const auto [it, fresh] = weld.emplace(std::array<double, 3>{p.x(), p.y(), p.z()}, int(m.vertices.size()));
        if (fresh) m.vertices.push_back(p);
        remap[src] = it->second;
      }
      t[k] = remap[src];
    }
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    const Eigen::Vector3d& a = m.vertices[t[0]];
    if ((m.vertices[t[1]] - a).cross(m.vertices[t[2]] - a).squaredNorm() == 0.0) continue;
    m.triangles.emplace_back(t[0], t[1], t[2]);
  }
  if (m.triangles.empty()) throw std::invalid_argument("mesh_cloud: the mesh has no non-degenerate triangles");
  res.topology = mesh_topology(m);
  if (opt.orient) res.triangles_flipped = orient_outward(m);

  std::vector<Eigen::Vector3d> V;
  std::vector<Tri> T;
  // Keep only referenced vertices, numbered in first-use order.
  {
    std::vector<int> used(m.vertices.size(), -1);
    for (const auto& tri : m.triangles) {
      Tri t{};
      for (int k = 0; k < 3; ++k) {
        if (used[tri[k]] < 0) used[tri[k]] = static_cast<int>(V.size()), V.push_back(m.vertices[tri[k]]);
        t[k] = used[tri[k]];
      }
      T.push_back(t);
    }
  }
  if (opt.max_edge > 0.0) {
    // Work bound: every final triangle has edges <= max_edge, so an area at most
    // sqrt(3)/4 max_edge^2; refuse before splitting when that already needs too many triangles.
    double area = 0.0;
    for (const Tri& t : T) area += 0.5 * (V[t[1]] - V[t[0]]).cross(V[t[2]] - V[t[0]]).norm();
    const double at_least = area / (0.4330127018922193 * opt.max_edge * opt.max_edge);
    if (!(at_least <= static_cast<double>(kMaxSplitTriangles)))
      throw InputError("mesh_cloud: splitting every edge to at most " + format_double(opt.max_edge) +
                       " m needs at least " + format_double(std::ceil(at_least)) + " triangles, more than the limit of " +
                       std::to_string(kMaxSplitTriangles));
    while (subdivide_pass(V, T, opt.max_edge)) {
      if (++res.passes > 64) throw std::logic_error("mesh_cloud: subdivision does not converge");
      if (T.size() > kMaxSplitTriangles)
        throw InputError("mesh_cloud: splitting every edge to at most " + format_double(opt.max_edge) +
                         " m makes more than the limit of " + std::to_string(kMaxSplitTriangles) + " triangles");
    }
  }

  // Vertex normals: angle-weighted face normals, fallbacks as documented.
  std::vector<Eigen::Vector3d> by_angle(V.size(), Eigen::Vector3d::Zero()), by_area = by_angle, first = by_angle;
  for (const auto& t : T) {
    const Eigen::Vector3d cr = (V[t[1]] - V[t[0]]).cross(V[t[2]] - V[t[0]]);
    const double len = cr.norm();
    if (len == 0.0) continue;
    const Eigen::Vector3d n = cr / len;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d u = V[t[(k + 1) % 3]] - V[t[k]], w = V[t[(k + 2) % 3]] - V[t[k]];
      const double angle = std::atan2(u.cross(w).norm(), u.dot(w));
      by_angle[t[k]] += angle * n;
      by_area[t[k]] += cr;
      if (first[t[k]].squaredNorm() == 0.0) first[t[k]] = n;
    }
  }
  PointCloud& c = res.cloud;
  c.points = V;
  c.normals.resize(V.size());
  for (std::size_t i = 0; i < V.size(); ++i) {
    const double scale = by_area[i].norm();
    Eigen::Vector3d n;
    if (by_angle[i].norm() > 1e-6) n = by_angle[i].normalized();
    else if (scale > 0.0 && by_area[i].norm() > 1e-6 * scale) n = by_area[i].normalized();
    else n = first[i];
    if (!(std::abs(n.norm() - 1.0) <= 1e-9)) throw std::logic_error("mesh_cloud: vertex without a normal");
    c.normals[i] = n;
  }
  c.faces = T;
  append_metadata(c.comments, {.sampler = "mesh-vertices", .max_edge = opt.max_edge, .faces = T.size()});
  return res;
}

MeshCloudResult mesh_cloud_from_file(const std::string& path, const MeshLoadOptions& load,
                                     const MeshCloudOptions& opt, std::vector<std::string>* warnings) {
  const std::string name = display_name(path);
  if (!std::isfinite(load.scale) || load.scale <= 0.0)
    throw InputError(name + ": scale: must be a positive finite number, got " + format_double(load.scale));
  if (!load.transform.allFinite()) throw InputError(name + ": transform: non-finite entry");
  const std::string bytes = read_all(path);
  if (bytes.empty()) throw InputError(name + ": empty file");
  if (is_point_cloud_ply(bytes)) throw InputError(name + ": no faces: a mesh cloud needs a triangle mesh");
  const bool stdio = path.empty() || path == "-";
  const TriangleMesh mesh = stdio ? load_mesh_from_memory(bytes, name, load) : load_mesh(path, load);
  MeshCloudResult res;
  try {
    res = mesh_cloud(mesh, opt);
  } catch (const std::invalid_argument& e) {
    throw InputError(name + ": " + std::string(e.what()).substr(std::string("mesh_cloud: ").size()));
  }
  const MeshTopology& t = res.topology;
  if (warnings && !t.closed()) warnings->push_back(open_mesh_warning(name, t));
  const auto head = write_metadata({.input_triangles = res.input_triangles});
  res.cloud.comments.insert(res.cloud.comments.begin(), head.begin(), head.end());
  return res;
}

}  // namespace fg

#include "geometry/triangle_mesh.hpp"

#include "geometry/union_find.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <numeric>
#include <vector>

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

}  // namespace

MeshTopology mesh_topology(const TriangleMesh& mesh) {
  MeshTopology topo;
  const std::vector<EdgeUse> e = edge_uses(mesh);
  BasicUnionFind<std::uint32_t> uf(mesh.triangles.size());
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

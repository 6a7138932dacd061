#include "envelope/fit/cluster_components.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>

namespace fg {

namespace {
int find_root(std::vector<int>& up, int v) {
  while (up[v] != v) v = up[v] = up[up[v]];
  return v;
}
}  // namespace

std::vector<int> mesh_components(std::size_t n, const std::vector<std::array<int, 3>>& faces, int* count) {
  std::vector<int> up(n);
  std::iota(up.begin(), up.end(), 0);
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int v : faces[f])
      if (v < 0 || static_cast<std::size_t>(v) >= n)
        throw std::invalid_argument("face " + std::to_string(f) + ": vertex index " + std::to_string(v) +
                                    " out of range (" + std::to_string(n) + " points)");
  for (const auto& f : faces)
    for (int j = 1; j < 3; ++j) {
      const int a = find_root(up, f[0]), b = find_root(up, f[j]);
      if (a != b) up[std::max(a, b)] = std::min(a, b);  // the root is the lowest vertex index
    }
  std::vector<int> part(n, -1), id_of_root(n, -1);
  int c = 0;
  for (std::size_t v = 0; v < n; ++v) {
    const int r = find_root(up, static_cast<int>(v));
    if (id_of_root[r] < 0) id_of_root[r] = c++;
    part[v] = id_of_root[r];
  }
  if (count) *count = c;
  return part;
}

std::vector<int> split_clusters(int k, const std::vector<long>& sizes) {
  const int c = static_cast<int>(sizes.size());
  if (c == 0) throw std::invalid_argument("split_clusters: no parts");
  if (k < c)
    throw std::invalid_argument("K = " + std::to_string(k) + " is smaller than the number of separate parts (" +
                                std::to_string(c) + "): every part needs a cluster");
  long total = 0;
  for (long s : sizes) {
    if (s <= 0) throw std::invalid_argument("split_clusters: empty part");
    total += s;
  }
  // One cluster each, then the other K - C by largest remainder of (K - C) * size / total.
  const long extra = k - c;
  std::vector<int> out(c, 1);
  std::vector<std::pair<long, int>> rem;  // (remainder numerator, part)
  long given = 0;
  for (int i = 0; i < c; ++i) {
    const long q = extra * sizes[i] / total;
    out[i] += static_cast<int>(q);
    given += q;
    rem.emplace_back(extra * sizes[i] - q * total, i);
  }
  std::stable_sort(rem.begin(), rem.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (long j = 0; j < extra - given; ++j) ++out[rem[j].second];
  return out;
}

ComponentClusterResult cluster_components(const std::vector<Eigen::Vector3d>& points,
                                          const std::vector<Eigen::Vector3d>& normals,
                                          const std::vector<std::array<int, 3>>& faces,
                                          const ComponentClusterOptions& opt) {
  const std::size_t n = points.size();
  if (normals.size() != n) throw std::invalid_argument("cluster_components: points and normals differ in length");
  ComponentClusterResult r;
  int parts = 0;
  r.part = mesh_components(n, faces, &parts);
  std::vector<std::vector<int>> members(parts);
  for (std::size_t v = 0; v < n; ++v) members[r.part[v]].push_back(static_cast<int>(v));
  std::vector<long> sizes(parts);
  for (int c = 0; c < parts; ++c) sizes[c] = static_cast<long>(members[c].size());
  r.part_k = split_clusters(opt.search.kmeans.k, sizes);
  std::vector<std::vector<std::array<int, 3>>> part_faces(parts);
  std::vector<int> local(n, -1);
  for (int c = 0; c < parts; ++c)
    for (std::size_t j = 0; j < members[c].size(); ++j) local[members[c][j]] = static_cast<int>(j);
  for (const auto& f : faces) part_faces[r.part[f[0]]].push_back({local[f[0]], local[f[1]], local[f[2]]});

  r.labels.assign(n, -1);
  int offset = 0;
  for (int c = 0; c < parts; ++c) {
    std::vector<Eigen::Vector3d> P, N;
    P.reserve(members[c].size()), N.reserve(members[c].size());
    for (int v : members[c]) P.push_back(points[v]), N.push_back(normals[v]);
    std::vector<double> W;
    if (opt.area_weights) W = mesh_vertex_areas(P, part_faces[c]);
    const std::vector<double>* weights = opt.area_weights ? &W : nullptr;
    KMeansResult km;
    if (opt.search_alpha) {
      AlphaSearchOptions so = opt.search;
      so.kmeans.k = r.part_k[c];
      so.fit.faces = &part_faces[c];
      so.kmeans.weights = weights;
      const AlphaSearchResult s = search_alpha(P, N, so);
      if (s.status != AlphaSearchResult::Status::ok) {
        r.status = ComponentClusterResult::Status::no_feasible_alpha;
        r.failed_part = c;
        return r;
      }
      r.alphas.push_back(s.alpha);
      r.volumes.push_back(s.volume);
      r.volume += s.volume;
      r.evaluations += s.evaluations;
      km = s.clustering;
    } else {
      KMeansOptions ko = opt.search.kmeans;
      ko.k = r.part_k[c];
      ko.weights = weights;
      km = normal_kmeans(P, N, ko);
      r.alphas.push_back(ko.alpha);
    }
    r.iterations += km.iterations;
    for (std::size_t j = 0; j < members[c].size(); ++j) r.labels[members[c][j]] = offset + km.labels[j];
    offset += r.part_k[c];
  }
  return r;
}

}  // namespace fg

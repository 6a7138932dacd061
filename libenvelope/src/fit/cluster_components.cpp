#include "envelope/fit/cluster_components.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <exception>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <string>

namespace fg {

namespace {
int find_root(std::vector<int>& up, int v) {
  while (up[v] != v) v = up[v] = up[up[v]];
  return v;
}
struct PartResult {
  bool ok = true;
  double alpha = 0.0, volume = 0.0;
  int evaluations = 0;
  KMeansResult km;
  std::vector<KnownFit> fitted;  // the re-ranking's full fit of km's clusters, or empty
  std::exception_ptr error;
};

// One part (vertices `members`, its faces renumbered to them) clustered on its own: the alpha
// search of Remark 1, or normal k-means at the given alpha.
PartResult cluster_part(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                        const std::vector<int>& members, const std::vector<std::array<int, 3>>& faces, int k,
                        const ComponentClusterOptions& opt) {
  std::vector<Eigen::Vector3d> P, N;
  P.reserve(members.size()), N.reserve(members.size());
  for (int v : members) P.push_back(points[v]), N.push_back(normals[v]);
  std::vector<double> W;
  if (opt.area_weights) W = mesh_vertex_areas(P, faces);
  const std::vector<double>* weights = opt.area_weights ? &W : nullptr;
  PartResult out;
  if (!opt.search_alpha) {
    KMeansOptions ko = opt.search.kmeans;
    ko.k = k;
    ko.weights = weights;
    out.km = normal_kmeans(P, N, ko);
    out.alpha = ko.alpha;
    return out;
  }
  AlphaSearchOptions so = opt.search;
  so.kmeans.k = k;
  so.fit.faces = &faces;
  so.kmeans.weights = weights;
  so.progress = nullptr;  // parts run concurrently: progress is counted in parts
  AlphaSearchResult s = search_alpha(P, N, so);
  out.ok = s.status == AlphaSearchResult::Status::ok;
  out.alpha = s.alpha, out.volume = s.volume, out.evaluations = s.evaluations, out.km = std::move(s.clustering);
  if (s.volume_is_full) out.fitted = std::move(s.fit.fitted);
  return out;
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

  // Every part on its own (concurrently with search.parallel, one slot each), then gathered in
  // part order: the result, and which part's error or status is reported (the lowest), do not
  // depend on scheduling.
  std::vector<PartResult> got(static_cast<std::size_t>(parts));
  std::mutex progress_lock;
  int finished = 0;
  const auto one = [&](int c) {
    try {
      got[c] = cluster_part(points, normals, members[c], part_faces[c], r.part_k[c], opt);
    } catch (...) {
      got[c].error = std::current_exception();
    }
    if (opt.search.progress) {
      const std::lock_guard<std::mutex> hold(progress_lock);
      opt.search.progress(static_cast<double>(++finished) / parts);
    }
  };
  if (opt.search.parallel)
    tbb::parallel_for(0, parts, one);
  else
    for (int c = 0; c < parts; ++c) one(c);
  r.labels.assign(n, -1);
  int offset = 0;
  for (int c = 0; c < parts; ++c) {
    if (got[c].error) std::rethrow_exception(got[c].error);
    if (!got[c].ok) {
      r.status = ComponentClusterResult::Status::no_feasible_alpha;
      r.failed_part = c;
      return r;
    }
    r.alphas.push_back(got[c].alpha);
    if (opt.search_alpha) {
      r.volumes.push_back(got[c].volume);
      r.volume += got[c].volume;
      r.evaluations += got[c].evaluations;
    }
    r.iterations += got[c].km.iterations;
    r.fitted.insert(r.fitted.end(), got[c].fitted.begin(), got[c].fitted.end());
    for (std::size_t j = 0; j < members[c].size(); ++j) r.labels[members[c][j]] = offset + got[c].km.labels[j];
    offset += r.part_k[c];
  }
  return r;
}

}  // namespace fg

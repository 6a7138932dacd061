// The only translation unit that includes PCL.
#include "envelope/estimate_normals.hpp"

#include <pcl/features/normal_3d.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cmath>
#include <queue>
#include <stdexcept>
#include <string>
#include <tuple>

namespace fg {

NormalEstimationResult estimate_normals(const std::vector<Eigen::Vector3d>& points,
                                        const NormalEstimationOptions& opt) {
  const std::size_t n = points.size();
  if (n < 3) throw std::invalid_argument("estimate_normals: need at least 3 points, got " + std::to_string(n));
  if (opt.knn < 3) throw std::invalid_argument("estimate_normals: --knn must be at least 3, got " + std::to_string(opt.knn));
  const int k = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(opt.knn), n));

  // PCL works in float; centre the cloud first so float keeps sub-micrometre resolution.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : points) centre += p;
  centre /= static_cast<double>(n);
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d q = points[i] - centre;
    (*cloud)[i] = pcl::PointXYZ(static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()));
  }
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(cloud);
  ne.setSearchMethod(tree);
  ne.setKSearch(k);
  pcl::PointCloud<pcl::Normal> pn;
  ne.compute(pn);

  NormalEstimationResult res;
  res.normals.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3d v(pn[i].normal_x, pn[i].normal_y, pn[i].normal_z);
    const double l = v.norm();
    if (!std::isfinite(l) || l < 0.5)
      throw std::invalid_argument("estimate_normals: point " + std::to_string(i) +
                                  ": degenerate neighbourhood (all neighbours coincide or are collinear)");
    res.normals[i] = v / l;
  }

  // Symmetric kNN graph (sorted adjacency: deterministic).
  std::vector<std::vector<std::uint32_t>> adj(n);
  std::vector<int> idx(k);
  std::vector<float> d2(k);
  for (std::size_t i = 0; i < n; ++i) {
    const int found = tree->nearestKSearch((*cloud)[i], k, idx, d2);
    for (int j = 0; j < found; ++j) {
      const auto o = static_cast<std::uint32_t>(idx[j]);
      if (o == i) continue;
      adj[i].push_back(o);
      adj[o].push_back(static_cast<std::uint32_t>(i));
    }
  }
  for (auto& a : adj) {
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
  }

  // How well normal j agrees with normal i after reflecting it in the plane that bisects the
  // link: on a circle (any smooth curved patch) the reflected n_j equals n_i exactly, also
  // around sharp leading and trailing edges and across the two sides of a thin plate, where
  // the plain n_i . n_j test (Hoppe et al. 1992) flips the wrong way.
  auto agreement = [&](std::uint32_t i, std::uint32_t j) {
    const Eigen::Vector3d d = (points[j] - points[i]).normalized();
    const Eigen::Vector3d& nj = res.normals[j];
    return res.normals[i].dot(nj - 2.0 * nj.dot(d) * d);
  };
  // Prim's minimum spanning tree (weight 1 - |agreement|) per component, flipping each node to
  // agree with its tree parent.
  std::vector<char> done(n, 0);
  using Item = std::tuple<double, std::uint32_t, std::uint32_t>;  // weight, node, parent
  for (std::uint32_t root = 0; root < n; ++root) {
    if (done[root]) continue;
    ++res.components;
    std::vector<std::uint32_t> comp;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
    pq.emplace(0.0, root, root);
    while (!pq.empty()) {
      const auto [w, v, parent] = pq.top();
      pq.pop();
      if (done[v]) continue;
      done[v] = 1;
      comp.push_back(v);
      if (v != parent && agreement(parent, v) < 0.0) res.normals[v] = -res.normals[v];
      for (std::uint32_t o : adj[v])
        if (!done[o]) pq.emplace(1.0 - std::abs(agreement(v, o)), o, v);
    }
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (std::uint32_t v : comp) c += points[v];
    c /= static_cast<double>(comp.size());
    std::size_t away = 0;
    for (std::uint32_t v : comp) away += res.normals[v].dot(points[v] - c) > 0.0 ? 1 : 0;
    if (2 * away < comp.size())
      for (std::uint32_t v : comp) res.normals[v] = -res.normals[v];
  }
  return res;
}

}  // namespace fg

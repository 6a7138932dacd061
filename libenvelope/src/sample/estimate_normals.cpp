// The only translation unit that includes PCL.
#include "envelope/sample/estimate_normals.hpp"

#include <pcl/common/eigen.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <stdexcept>
#include <string>
#include <tuple>
#include <unordered_map>

namespace fg {

namespace {

// Tuned on the bundled blades at 20k and 100k points (estimate_normals_test prints the table).
constexpr double kLinkMisfit = 0.01;   // a graph link needs 1 - |reflected agreement| <= this
constexpr double kNoseInPlane = 0.4;   // nose: fewer than this share of neighbours in the plane
constexpr double kNoseOffset = 0.3;    //   and q_i this far (x radius) from their mean
constexpr double kBulge = 0.05;        // |bulge| above this is evidence of the outward side

struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  bool ok = false;
};

// PCA plane of the points q[idx[m]] for the marked m: normal = smallest-eigenvalue direction
// (PCL's eigen33). Not ok when the points coincide or lie on a line.
Plane pca_plane(const std::vector<Eigen::Vector3d>& q, const std::vector<std::uint32_t>& idx,
                const std::vector<char>& use) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  int m = 0;
  for (std::size_t k = 0; k < idx.size(); ++k)
    if (use[k]) mean += q[idx[k]], ++m;
  Plane pl;
  if (m < 3) return pl;
  mean /= m;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < idx.size(); ++k)
    if (use[k]) {
      const Eigen::Vector3d d = q[idx[k]] - mean;
      cov += d * d.transpose();
    }
  Eigen::Matrix3d vec;
  Eigen::Vector3d val;
  pcl::eigen33(cov, vec, val);  // ascending eigenvalues
  if (!(val[2] > 0.0) || !(val[1] > 1e-10 * val[2]) || !vec.col(0).allFinite()) return pl;
  pl.normal = vec.col(0).normalized();
  pl.ok = pl.normal.allFinite();
  return pl;
}

// sin of the elevation of q_j above the plane through q_i with unit normal n.
double elevation(const Eigen::Vector3d& n, const Eigen::Vector3d& qi, const Eigen::Vector3d& qj) {
  const Eigen::Vector3d d = qj - qi;
  const double l = d.norm();
  return l > 0.0 ? std::abs(n.dot(d)) / l : 0.0;
}

// Uniform hash grid of splats (disc of radius r_j around q_j in the plane normal to n_j), for
// first-hit ray queries. Each splat is listed in every cell its bounding box touches.
class SplatGrid {
 public:
  SplatGrid(const std::vector<Eigen::Vector3d>& q, const std::vector<Eigen::Vector3d>& n,
            const std::vector<double>& r, double cell)
      : q_(q), n_(n), r_(r), cell_(cell) {
    lo_ = hi_ = q[0];
    for (std::size_t j = 0; j < q.size(); ++j) {
      lo_ = lo_.cwiseMin(q[j] - Eigen::Vector3d::Constant(r[j]));
      hi_ = hi_.cwiseMax(q[j] + Eigen::Vector3d::Constant(r[j]));
    }
    std::vector<std::pair<std::uint64_t, std::uint32_t>> entries;
    for (std::size_t j = 0; j < q.size(); ++j) {
      const Eigen::Vector3i a = cell_of(q[j] - Eigen::Vector3d::Constant(r[j]));
      const Eigen::Vector3i b = cell_of(q[j] + Eigen::Vector3d::Constant(r[j]));
      for (int x = a.x(); x <= b.x(); ++x)
        for (int y = a.y(); y <= b.y(); ++y)
          for (int z = a.z(); z <= b.z(); ++z) entries.emplace_back(key({x, y, z}), static_cast<std::uint32_t>(j));
    }
    std::sort(entries.begin(), entries.end());
    occupied_.assign(kBits / 64, 0);
    for (const auto& e : entries) occupied_[bit(e.first) >> 6] |= 1ull << (bit(e.first) & 63);
    range_.reserve(entries.size() / 4);
    items_.resize(entries.size());
    for (std::size_t e = 0; e < entries.size(); ++e) {
      items_[e] = entries[e].second;
      if (e == 0 || entries[e].first != entries[e - 1].first) range_[entries[e].first] = {e, e};
      range_[entries[e].first].second = e + 1;
    }
  }

  // First splat hit by the ray o + t dir, t > t_min, that `skip` does not reject; -1 if none.
  // Splats seen within 15 degrees of edge-on are ignored (a grazing ray says nothing).
  template <class Skip>
  std::int64_t first_hit(const Eigen::Vector3d& o, const Eigen::Vector3d& dir, double t_min, Skip skip) const {
    // Amanatides-Woo traversal from the entry of the ray into the grid box.
    Eigen::Vector3i c = cell_of(o), step;
    Eigen::Vector3d t_next, t_delta;
    const Eigen::Vector3i last_lo = cell_of(lo_), last_hi = cell_of(hi_);
    for (int a = 0; a < 3; ++a) {
      if (dir[a] > 0) {
        step[a] = 1;
        t_next[a] = ((c[a] + 1) * cell_ - o[a]) / dir[a];
        t_delta[a] = cell_ / dir[a];
      } else if (dir[a] < 0) {
        step[a] = -1;
        t_next[a] = (c[a] * cell_ - o[a]) / dir[a];
        t_delta[a] = -cell_ / dir[a];
      } else {
        step[a] = 0;
        t_next[a] = t_delta[a] = std::numeric_limits<double>::infinity();
      }
    }
    double best = std::numeric_limits<double>::infinity(), t_cell = 0.0;
    std::int64_t hit = -1;
    while (t_cell <= best) {
      for (int a = 0; a < 3; ++a)
        if ((step[a] > 0 && c[a] > last_hi[a]) || (step[a] < 0 && c[a] < last_lo[a])) return hit;
      const std::uint64_t kc = key(c);
      const std::uint64_t b = bit(kc);
      const auto it = (occupied_[b >> 6] >> (b & 63)) & 1 ? range_.find(kc) : range_.end();
      if (it != range_.end())
        for (std::size_t e = it->second.first; e < it->second.second; ++e) {
          const std::uint32_t j = items_[e];
          const double den = n_[j].dot(dir);
          if (std::abs(den) < 0.26) continue;
          const double t = n_[j].dot(q_[j] - o) / den;
          if (!(t > t_min) || t >= best) continue;
          if ((o + t * dir - q_[j]).squaredNorm() >= r_[j] * r_[j] || skip(j)) continue;
          best = t;
          hit = j;
        }
      const int a = t_next[0] < t_next[1] ? (t_next[0] < t_next[2] ? 0 : 2) : (t_next[1] < t_next[2] ? 1 : 2);
      t_cell = t_next[a];
      t_next[a] += t_delta[a];
      c[a] += step[a];
    }
    return hit;
  }

 private:
  Eigen::Vector3i cell_of(const Eigen::Vector3d& p) const {
    return {static_cast<int>(std::floor(p.x() / cell_)), static_cast<int>(std::floor(p.y() / cell_)),
            static_cast<int>(std::floor(p.z() / cell_))};
  }
  static std::uint64_t key(const Eigen::Vector3i& c) {
    auto b = [](int x) { return static_cast<std::uint64_t>(static_cast<std::uint32_t>(x)) & 0x1FFFFF; };
    return (b(c.x()) << 42) | (b(c.y()) << 21) | b(c.z());
  }
  // A bitmap over hashed cell keys: a clear bit proves the cell empty without a map lookup.
  static constexpr std::uint64_t kBits = 1ull << 24;
  static std::uint64_t bit(std::uint64_t key) { return (key * 0x9E3779B97F4A7C15ull) >> 40; }
  std::vector<std::uint64_t> occupied_;
  const std::vector<Eigen::Vector3d>& q_;
  const std::vector<Eigen::Vector3d>& n_;
  const std::vector<double>& r_;
  double cell_;
  Eigen::Vector3d lo_, hi_;
  std::vector<std::uint32_t> items_;
  std::unordered_map<std::uint64_t, std::pair<std::size_t, std::size_t>> range_;
};


using KdTree = pcl::search::KdTree<pcl::PointXYZ>;

// Per point: the k nearest (itself first), a robust plane, which neighbours lie in it.
struct Neighbourhoods {
  int k = 0;
  std::vector<std::uint32_t> nbr;     // n x k
  std::vector<char> inlier;           // n x k: neighbour j lies in point i's plane
  std::vector<double> radius;         // distance to the k-th neighbour: the splat radius
  std::vector<char> degenerate;
  std::vector<double> bulge;          // n . (q_i - neighbourhood mean) / radius
  std::vector<Eigen::Vector3d> normals;
  Neighbourhoods(std::size_t n, int k)
      : k(k), nbr(n * k), inlier(n * k, 0), radius(n, 0.0), degenerate(n, 0), bulge(n, 0.0), normals(n) {}
};

// Best plane through q_i and two of its nearest 8 (the side of a thin plate that q_i is on holds
// more of its neighbours than the far side), scored by a soft inlier count. Returns the score
// (-1: no triple spans a plane) and its unit normal in best_n.
double seed_plane(const std::vector<Eigen::Vector3d>& q, std::size_t i, const std::vector<std::uint32_t>& nb, int k,
                  double sin_band, Eigen::Vector3d& best_n) {
  const int near = std::min(k, 8);
  best_n = Eigen::Vector3d::Zero();
  double best_score = -1.0;
  for (int a = 1; a < near; ++a)
    for (int b = a + 1; b < near; ++b) {
      Eigen::Vector3d c = (q[nb[a]] - q[i]).cross(q[nb[b]] - q[i]);
      const double l = c.norm();
      const double scale = (q[nb[a]] - q[i]).norm() * (q[nb[b]] - q[i]).norm();
      if (!(l > 0.2 * scale)) continue;  // nearly collinear triple: its plane is ill-defined
      c /= l;
      double score = 0.0;
      for (int j = 1; j < k; ++j) {
        const double e = elevation(c, q[i], q[nb[j]]) / sin_band;
        if (e < 1.0) score += 1.0 - e * e;
      }
      if (score > best_score) best_score = score, best_n = c;
    }
  return best_score;
}

// The plane of point i's neighbourhood nb: the seed plane refined twice by PCA of its band,
// else plain PCA of the whole neighbourhood. use: scratch of size k.
Plane neighbourhood_plane(const std::vector<Eigen::Vector3d>& q, std::size_t i, const std::vector<std::uint32_t>& nb,
                          int k, double sin_band, std::vector<char>& use) {
  Eigen::Vector3d best_n;
  const double best_score = seed_plane(q, i, nb, k, sin_band, best_n);
  Plane pl;
  if (best_score >= 0.0) {
    for (int it = 0; it < 2; ++it) {
      const Eigen::Vector3d nn = pl.ok ? pl.normal : best_n;
      for (int j = 0; j < k; ++j) use[j] = j == 0 || elevation(nn, q[i], q[nb[j]]) < sin_band;
      const Plane p2 = pca_plane(q, nb, use);
      if (!p2.ok) break;
      pl = p2;
    }
  }
  if (!pl.ok) {  // no clear plane: plain PCA of the whole neighbourhood
    std::fill(use.begin(), use.end(), 1);
    pl = pca_plane(q, nb, use);
  }
  return pl;
}

// The k nearest of point i, self first even among duplicates, the rest by exact distance, then
// index (a short search repeats the nearest); the splat radius in h.radius[i].
void nearest_neighbours(const KdTree& tree, const pcl::PointCloud<pcl::PointXYZ>& cloud,
                        const std::vector<Eigen::Vector3d>& q, std::size_t i, int k, std::vector<int>& idx,
                        std::vector<float>& d2, std::vector<std::uint32_t>& nb, Neighbourhoods& h) {
  const int found = tree.nearestKSearch(cloud[i], k, idx, d2);
  std::vector<std::pair<double, std::uint32_t>> by;
  for (int j = 0; j < found; ++j) {
    const auto o = static_cast<std::uint32_t>(idx[j]);
    by.emplace_back(o == i ? -1.0 : (q[o] - q[i]).squaredNorm(), o);
  }
  std::sort(by.begin(), by.end());
  for (int j = 0; j < k; ++j) nb[j] = j < found ? by[j].second : by[0].second;
  h.radius[i] = std::sqrt(std::max(0.0, by.back().first));
}

// Point i's PCA normal, inliers and bulge, from its plane pl and neighbourhood nb.
void record_plane(const std::vector<Eigen::Vector3d>& q, std::size_t i, const std::vector<std::uint32_t>& nb,
                  double sin_band, const Plane& pl, Neighbourhoods& h) {
  const int k = h.k;
  int in_plane = 0;
  for (int j = 0; j < k; ++j) {
    h.nbr[i * k + j] = nb[j];
    h.inlier[i * k + j] = j > 0 && elevation(pl.normal, q[i], q[nb[j]]) < sin_band;
    in_plane += h.inlier[i * k + j];
  }
  // How far q_i stands out of its neighbourhood along the normal: towards the outside at
  // convex bends and on either face of a plate thinner than the neighbourhood.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int j = 0; j < k; ++j) mean += q[nb[j]];
  const Eigen::Vector3d offset = q[i] - mean / k;
  h.normals[i] = pl.normal;
  h.bulge[i] = h.radius[i] > 0.0 ? pl.normal.dot(offset) / h.radius[i] : 0.0;
  // A nose (a leading or trailing edge sharper than the sampling): no plane holds most of
  // the neighbours, and the offset from their mean is the better normal.
  if (in_plane < kNoseInPlane * (k - 1) && offset.norm() > kNoseOffset * h.radius[i]) {
    h.normals[i] = offset.normalized();
    h.bulge[i] = offset.norm() / h.radius[i];
  }
}

// Every point's neighbourhood and unsigned normal (q centred, cloud its float copy).
Neighbourhoods local_planes(const std::vector<Eigen::Vector3d>& q, const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud,
                            int k, double sin_band) {
  const std::size_t n = q.size();
  KdTree tree;
  tree.setInputCloud(cloud);
  Neighbourhoods h(n, k);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 512), [&](const tbb::blocked_range<std::size_t>& rg) {
    std::vector<int> idx(k);
    std::vector<float> d2(k);
    std::vector<std::uint32_t> nb(k);
    std::vector<char> use(k);
    for (std::size_t i = rg.begin(); i != rg.end(); ++i) {
      nearest_neighbours(tree, *cloud, q, i, k, idx, d2, nb, h);
      const Plane pl = neighbourhood_plane(q, i, nb, k, sin_band, use);
      if (!pl.ok) {
        h.degenerate[i] = 1;
        continue;
      }
      record_plane(q, i, nb, sin_band, pl, h);
    }
  });
  for (std::size_t i = 0; i < n; ++i)
    if (h.degenerate[i])
      throw std::invalid_argument("estimate_normals: point " + std::to_string(i) +
                                  ": degenerate neighbourhood (all neighbours coincide or are collinear)");
  return h;
}

// Reflected agreement of n_j with n_i: n_j mirrored in the plane bisecting the link equals
// n_i on any circle through both points, so it also holds around sharp bends. Computed once
// with the PCA signs; with signs s_i it is s_i s_j a0_ij.
double agreement0(const std::vector<Eigen::Vector3d>& q, const std::vector<Eigen::Vector3d>& n0, std::uint32_t i,
                  std::uint32_t j) {
  const Eigen::Vector3d d = (q[j] - q[i]).normalized();
  const Eigen::Vector3d& nj = n0[j];
  return n0[i].dot(nj - 2.0 * nj.dot(d) * d);
}

// Links of the orientation graph: neighbour pairs that fit one smooth sheet (a link across a
// thin plate does not: its normals are parallel but the link leaves both planes). Point i's
// links are link[off[i] .. off[i + 1]), with their a0; knn_a0 is a0 to every neighbour.
struct OrientationGraph {
  std::vector<std::size_t> off;
  std::vector<std::uint32_t> link;
  std::vector<double> a0;
  std::vector<double> knn_a0;  // n x k, linked or not
};

OrientationGraph orientation_graph(const std::vector<Eigen::Vector3d>& q, const std::vector<Eigen::Vector3d>& n0,
                                   const Neighbourhoods& h) {
  const std::size_t n = q.size();
  const int k = h.k;
  OrientationGraph g;
  std::vector<char> keep(n * k, 0);
  g.knn_a0.assign(n * k, 0.0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const tbb::blocked_range<std::size_t>& rg) {
    for (std::size_t i = rg.begin(); i != rg.end(); ++i)
      for (int j = 1; j < k; ++j) {
        const std::uint32_t o = h.nbr[i * k + j];
        if (o == i) continue;
        g.knn_a0[i * k + j] = agreement0(q, n0, static_cast<std::uint32_t>(i), o);
        keep[i * k + j] = 1.0 - std::abs(g.knn_a0[i * k + j]) <= kLinkMisfit;
      }
  });
  std::vector<std::uint64_t> edges;
  for (std::size_t i = 0; i < n; ++i)
    for (int j = 1; j < k; ++j)
      if (keep[i * k + j]) {
        const std::uint64_t a = std::min<std::uint64_t>(i, h.nbr[i * k + j]), b = std::max<std::uint64_t>(i, h.nbr[i * k + j]);
        edges.push_back(a << 32 | b);
      }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  g.off.assign(n + 1, 0);
  for (std::uint64_t e : edges) ++g.off[(e >> 32) + 1], ++g.off[(e & 0xFFFFFFFFu) + 1];
  for (std::size_t i = 0; i < n; ++i) g.off[i + 1] += g.off[i];
  g.link.resize(g.off[n]);
  g.a0.resize(g.off[n]);
  std::vector<std::size_t> fill(g.off.begin(), g.off.end() - 1);
  for (std::uint64_t e : edges) {
    const auto a = static_cast<std::uint32_t>(e >> 32), b = static_cast<std::uint32_t>(e & 0xFFFFFFFFu);
    const double ag = agreement0(q, n0, a, b);
    g.link[fill[a]] = b, g.a0[fill[a]++] = ag;
    g.link[fill[b]] = a, g.a0[fill[b]++] = ag;
  }
  return g;
}

// Per point, rays along +-n0 and the first splat each hits (-1: it leaves the cloud).
void splat_hits(const std::vector<Eigen::Vector3d>& q, const std::vector<Eigen::Vector3d>& n0, const Neighbourhoods& h,
                std::vector<std::int64_t>& hit_plus, std::vector<std::int64_t>& hit_minus) {
  const std::size_t n = q.size();
  const int k = h.k;
  hit_plus.assign(n, -1), hit_minus.assign(n, -1);
  std::vector<double> sorted_r = h.radius;
  std::nth_element(sorted_r.begin(), sorted_r.begin() + n / 2, sorted_r.end());
  const double cell = std::max(2.0 * sorted_r[n / 2], 1e-9);
  const SplatGrid grid(q, n0, h.radius, cell);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 64), [&](const tbb::blocked_range<std::size_t>& rg) {
    for (std::size_t i = rg.begin(); i != rg.end(); ++i) {
      auto skip = [&](std::uint32_t j) {  // the point itself and its own sheet
        if (j == i) return true;
        for (int m = 1; m < k; ++m)
          if (h.nbr[i * k + m] == j) return h.inlier[i * k + m] != 0;
        return false;
      };
      hit_plus[i] = grid.first_hit(q[i], n0[i], 0.05 * h.radius[i], skip);
      hit_minus[i] = grid.first_hit(q[i], -n0[i], 0.05 * h.radius[i], skip);
    }
  });
}

// Prim's minimum spanning tree (weight 1 - |a0|) per connected part, each node signed to
// agree with its tree parent. Returns the parts; comp_of[v] is v's part.
std::vector<std::vector<std::uint32_t>> spanning_signs(const OrientationGraph& g, std::size_t n,
                                                       std::vector<signed char>& sign,
                                                       std::vector<std::uint32_t>& comp_of) {
  sign.assign(n, 1);
  comp_of.assign(n, 0);
  std::vector<std::vector<std::uint32_t>> comps;
  std::vector<char> done(n, 0);
  using Item = std::tuple<double, std::uint32_t, std::uint32_t, double>;  // weight, node, parent, a0
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
  for (std::uint32_t root = 0; root < n; ++root) {
    if (done[root]) continue;
    const auto id = static_cast<std::uint32_t>(comps.size());
    comps.emplace_back();
    pq.emplace(0.0, root, root, 1.0);
    while (!pq.empty()) {
      const auto [w, v, parent, a] = pq.top();
      pq.pop();
      if (done[v]) continue;
      done[v] = 1;
      comp_of[v] = id;
      comps[id].push_back(v);
      sign[v] = static_cast<signed char>(sign[parent] * a < 0.0 ? -1 : 1);
      for (std::size_t e = g.off[v]; e < g.off[v + 1]; ++e)
        if (!done[g.link[e]]) pq.emplace(1.0 - std::abs(g.a0[e]), g.link[e], v, g.a0[e]);
    }
  }
  return comps;
}

// Evidence e_i that +n0_i is outward (+1), inward (-1) or unclear (0). A ray that leaves the
// cloud started outside; with `oriented`, one whose first hit is the front of a splat of
// another part started outside too, the back: inside.
void judge_evidence(bool oriented, const std::vector<Eigen::Vector3d>& n0, const Neighbourhoods& h,
                    const std::vector<std::int64_t>& hit_plus, const std::vector<std::int64_t>& hit_minus,
                    const std::vector<signed char>& sign, const std::vector<std::uint32_t>& comp_of,
                    std::vector<int>& evidence) {
  const std::size_t n = n0.size();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& rg) {
    for (std::size_t i = rg.begin(); i != rg.end(); ++i) {
      auto outside = [&](std::int64_t hit, double dir) {  // +1 outside, -1 inside, 0 unknown
        if (hit < 0) return 1;
        if (!oriented || comp_of[hit] == comp_of[i]) return 0;
        return dir * sign[hit] * n0[hit].dot(n0[i]) < 0.0 ? 1 : -1;
      };
      int e = outside(hit_plus[i], 1.0) - outside(hit_minus[i], -1.0);
      if (std::abs(h.bulge[i]) > kBulge) e += h.bulge[i] > 0.0 ? 2 : -2;  // outweighs one ray
      evidence[i] = e > 0 ? 1 : (e < 0 ? -1 : 0);
    }
  });
}

// Local clean-up: each point takes the sign its links and its own evidence favour, up to three
// sweeps.
void clean_up_signs(const OrientationGraph& g, const Neighbourhoods& h, const std::vector<int>& evidence,
                    std::vector<signed char>& sign) {
  const std::size_t n = sign.size();
  const int k = h.k;
  for (int sweep = 0; sweep < 3; ++sweep) {
    std::vector<char> flip(n, 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& rg) {
      for (std::size_t i = rg.begin(); i != rg.end(); ++i) {
        double s = evidence[i];
        for (std::size_t e = g.off[i]; e < g.off[i + 1]; ++e) s += sign[g.link[e]] * g.a0[e];
        // A point without links and evidence follows its neighbours' reflected agreement.
        if (g.off[i] == g.off[i + 1] && evidence[i] == 0)
          for (int j = 1; j < k; ++j) s += sign[h.nbr[i * k + j]] * g.knn_a0[i * k + j];
        flip[i] = sign[i] * s < 0.0;
      }
    });
    std::size_t flips = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (flip[i]) sign[i] = static_cast<signed char>(-sign[i]), ++flips;
    if (flips == 0) break;
  }
}

}  // namespace

NormalEstimationResult estimate_normals(const std::vector<Eigen::Vector3d>& points,
                                        const NormalEstimationOptions& opt) {
  const std::size_t n = points.size();
  if (n < 3) throw std::invalid_argument("estimate_normals: need at least 3 points, got " + std::to_string(n));
  if (opt.knn < 3) throw std::invalid_argument("estimate_normals: knn must be at least 3, got " + std::to_string(opt.knn));
  if (!(opt.plane_angle_deg > 0.0 && opt.plane_angle_deg < 90.0))
    throw std::invalid_argument("estimate_normals: plane_angle_deg must be in (0, 90), got " +
                                std::to_string(opt.plane_angle_deg));
  const int k = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(opt.knn), n));
  const double sin_band = std::sin(opt.plane_angle_deg * M_PI / 180.0);

  // Centred copy (the k-d tree is float: centring keeps sub-micrometre resolution).
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : points) centre += p;
  centre /= static_cast<double>(n);
  std::vector<Eigen::Vector3d> q(n);
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    q[i] = points[i] - centre;
    (*cloud)[i] = pcl::PointXYZ(static_cast<float>(q[i].x()), static_cast<float>(q[i].y()), static_cast<float>(q[i].z()));
  }

  const Neighbourhoods h = local_planes(q, cloud, k, sin_band);
  const std::vector<Eigen::Vector3d>& n0 = h.normals;
  const OrientationGraph g = orientation_graph(q, n0, h);
  std::vector<std::int64_t> hit_plus, hit_minus;
  splat_hits(q, n0, h, hit_plus, hit_minus);
  std::vector<signed char> sign;
  std::vector<std::uint32_t> comp_of;
  const std::vector<std::vector<std::uint32_t>> comps = spanning_signs(g, n, sign, comp_of);
  NormalEstimationResult res;
  res.components = comps.size();
  res.component = comp_of;

  std::vector<int> evidence(n, 0);
  for (int pass = 0; pass < 2; ++pass) {
    judge_evidence(pass > 0, n0, h, hit_plus, hit_minus, sign, comp_of, evidence);
    // Per part: outward by the sum of its points' evidence.
    for (const auto& c : comps) {
      long sum = 0;
      for (std::uint32_t v : c) sum += sign[v] * evidence[v];
      if (sum < 0)
        for (std::uint32_t v : c) sign[v] = static_cast<signed char>(-sign[v]);
    }
    clean_up_signs(g, h, evidence, sign);
  }
  res.normals.resize(n);
  for (std::size_t i = 0; i < n; ++i) res.normals[i] = sign[i] * n0[i];
  return res;
}

}  // namespace fg

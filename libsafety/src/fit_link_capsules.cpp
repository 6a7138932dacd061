#include "safety/fit_link_capsules.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <numeric>
#include <stdexcept>
#include <string>

#include "safety/segment_sigma.hpp"

namespace fg {

double capsule_volume(const LinkCapsule& c) {
  const double r = c.radius;
  return M_PI * r * r * (c.b - c.a).norm() + 4.0 / 3.0 * M_PI * r * r * r;
}

double capsule_union_volume(const std::vector<LinkCapsule>& capsules, double spacing) {
  if (!(spacing > 0.0) || !std::isfinite(spacing))
    throw std::invalid_argument("capsule_union_volume: spacing must be > 0 m");
  if (capsules.empty()) return 0.0;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const LinkCapsule& c : capsules) {
    const Eigen::Vector3d r = Eigen::Vector3d::Constant(c.radius);
    lo = lo.cwiseMin(c.a.cwiseMin(c.b) - r);
    hi = hi.cwiseMax(c.a.cwiseMax(c.b) + r);
  }
  const Eigen::Vector3i n = ((hi - lo) / spacing).array().ceil().cast<int>().max(1);
  std::int64_t inside = 0;
  for (int i = 0; i < n.x(); ++i)
    for (int j = 0; j < n.y(); ++j)
      for (int k = 0; k < n.z(); ++k) {
        const Eigen::Vector3d p = lo + spacing * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5);
        for (const LinkCapsule& c : capsules)
          if (point_segment_distance(p, c.a, c.b) <= c.radius) {
            ++inside;
            break;
          }
      }
  return static_cast<double>(inside) * spacing * spacing * spacing;
}

namespace {

using Points = std::vector<Eigen::Vector3d>;

double largest_distance(const Points& P, const std::vector<int>& idx, const Eigen::Vector3d& a,
                        const Eigen::Vector3d& b) {
  double r = 0.0;
  for (int i : idx) r = std::max(r, point_segment_distance(P[i], a, b));
  return r;
}

double volume(double r, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return M_PI * r * r * (b - a).norm() + 4.0 / 3.0 * M_PI * r * r * r;
}

struct SubsetObjective {
  const Points* P;
  const std::vector<int>* idx;
};

double subset_volume(unsigned n, const double* x, double* grad, void* data) {
  (void)n;
  (void)grad;
  const auto* s = static_cast<const SubsetObjective*>(data);
  const Eigen::Vector3d a(x[0], x[1], x[2]), b(x[3], x[4], x[5]);
  return volume(largest_distance(*s->P, *s->idx, a, b), a, b);
}

// Local search from x (a, b) on the points idx; x is replaced by the result.
void local_search(const Points& P, const std::vector<int>& idx, std::array<double, 6>& x, double step) {
  SubsetObjective obj{&P, &idx};
  nlopt::opt o(nlopt::LN_SBPLX, 6);
  o.set_min_objective(subset_volume, &obj);
  o.set_xtol_abs(1e-7);
  o.set_ftol_rel(1e-10);
  o.set_maxeval(6000);
  o.set_initial_step(step);
  std::vector<double> v(x.begin(), x.end());
  double f = 0.0;
  try {
    o.optimize(v, f);
  } catch (const std::exception&) {  // roundoff-limited: v holds the best point found
  }
  std::copy(v.begin(), v.end(), x.begin());
}

// The smallest-volume capsule (local) holding the points idx (non-empty).
LinkCapsule min_volume_capsule(const Points& P, const std::vector<int>& idx) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int i : idx) c += P[i];
  c /= static_cast<double>(idx.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (int i : idx) C += (P[i] - c) * (P[i] - c).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  // Working subset: the extremes along many directions, then the points farthest outside.
  std::vector<int> work;
  std::vector<char> in(P.size(), 0);
  auto add = [&](int i) {
    if (!in[i]) {
      in[i] = 1;
      work.push_back(i);
    }
  };
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz) {
        if (!dx && !dy && !dz) continue;
        const Eigen::Vector3d d = es.eigenvectors() * Eigen::Vector3d(dx, dy, dz);
        int best = idx[0];
        for (int i : idx)
          if (P[i].dot(d) > P[best].dot(d)) best = i;
        add(best);
      }
  double extent = 0.0;
  for (int i : idx) extent = std::max(extent, (P[i] - c).norm());
  const double step = std::max(0.1 * extent, 1e-4);
  // Starts: the segment spanning half the points' range along each principal axis, and a
  // quarter along the longest.
  std::vector<std::array<double, 6>> starts;
  for (int ax = 2; ax >= 0; --ax) {
    const Eigen::Vector3d u = es.eigenvectors().col(ax);
    double tmin = 0.0, tmax = 0.0;
    for (int i : idx) {
      const double t = (P[i] - c).dot(u);
      tmin = std::min(tmin, t);
      tmax = std::max(tmax, t);
    }
    for (double s : {0.5, 0.25}) {
      if (ax < 2 && s < 0.5) continue;
      const Eigen::Vector3d a = c + s * tmin * u, b = c + s * tmax * u;
      starts.push_back({a.x(), a.y(), a.z(), b.x(), b.y(), b.z()});
    }
  }
  std::array<double, 6> best{};
  double best_v = std::numeric_limits<double>::infinity();
  for (int round = 0; round < 60; ++round) {
    for (auto& x : starts) local_search(P, work, x, step);
    best_v = std::numeric_limits<double>::infinity();
    for (const auto& x : starts) {
      SubsetObjective so{&P, &work};
      const double v = subset_volume(6, x.data(), nullptr, &so);
      if (v < best_v) {
        best_v = v;
        best = x;
      }
    }
    const Eigen::Vector3d a(best[0], best[1], best[2]), b(best[3], best[4], best[5]);
    const double r_work = largest_distance(P, work, a, b);
    // The points outside the subset's capsule, farthest first.
    std::vector<std::pair<double, int>> out;
    for (int i : idx) {
      const double d = point_segment_distance(P[i], a, b);
      if (d > r_work * (1.0 + 1e-9) + 1e-12) out.push_back({-d, i});
    }
    if (out.empty()) break;
    std::sort(out.begin(), out.end());
    for (std::size_t j = 0; j < out.size() && j < 64; ++j) add(out[j].second);
  }
  LinkCapsule cap;
  cap.a = Eigen::Vector3d(best[0], best[1], best[2]);
  cap.b = Eigen::Vector3d(best[3], best[4], best[5]);
  cap.radius = largest_distance(P, idx, cap.a, cap.b);
  return cap;
}

// The distinct corners of the triangles assigned to capsule c.
std::vector<std::vector<int>> corner_groups(const std::vector<std::array<int, 3>>& T, const std::vector<int>& assign,
                                            int k, std::size_t nv) {
  std::vector<std::vector<int>> groups(k);
  std::vector<int> mark(nv, -1);
  for (int c = 0; c < k; ++c) {
    for (std::size_t t = 0; t < T.size(); ++t)
      if (assign[t] == c)
        for (int v : T[t])
          if (mark[v] != c) {
            mark[v] = c;
            groups[c].push_back(v);
          }
  }
  return groups;
}

// How far the triangle's farthest corner is outside capsule c (negative: inside).
double excess(const Points& P, const std::array<int, 3>& t, const LinkCapsule& c) {
  double d = 0.0;
  for (int v : t) d = std::max(d, point_segment_distance(P[v], c.a, c.b));
  return d - c.radius;
}


constexpr double kScoreCells = 80.0;

struct Grouping {
  std::vector<int> assign;         // per triangle
  std::vector<LinkCapsule> caps;   // per group, holding its triangles' corners
  double score = std::numeric_limits<double>::infinity();  // union volume, m^3
};

// The capsules of the groups of `assign` and their union volume. With `keep`, groups other than
// `changed` and k - 1 keep keep's capsules (their triangles did not move).
Grouping fit_assignment(const Points& P, const std::vector<std::array<int, 3>>& T, std::vector<int> assign, int k,
                        double spacing, const std::vector<LinkCapsule>* keep = nullptr, int changed = -1) {
  Grouping g;
  const auto groups = corner_groups(T, assign, k, P.size());
  for (int c = 0; c < k; ++c) {
    if (groups[c].empty()) return g;  // score stays infinite
    if (keep && c != changed && c != k - 1) g.caps.push_back((*keep)[c]);
    else g.caps.push_back(min_volume_capsule(P, groups[c]));
  }
  g.assign = std::move(assign);
  g.score = capsule_union_volume(g.caps, spacing);
  return g;
}

// Split step: one group of `base` cut in two by a plane (normal = one of its principal axes or
// a diagonal of them, through a quantile of its triangle centroids); the best cut of all groups.
Grouping best_split(const Points& P, const std::vector<std::array<int, 3>>& T, const Points& centroids,
                    const Grouping& base, int k, double spacing) {
  Grouping best;
  for (int g = 0; g < k - 1; ++g) {
    std::vector<std::size_t> members;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (std::size_t t = 0; t < T.size(); ++t)
      if (base.assign[t] == g) {
        members.push_back(t);
        c += centroids[t];
      }
    if (members.size() < 2) continue;
    c /= static_cast<double>(members.size());
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (std::size_t t : members) C += (centroids[t] - c) * (centroids[t] - c).transpose();
    const Eigen::Matrix3d E = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(C).eigenvectors();
    std::vector<Eigen::Vector3d> normals = {E.col(2), E.col(1), E.col(0)};
    for (int i = 0; i < 3; ++i)
      for (int j = i + 1; j < 3; ++j) {
        normals.push_back((E.col(i) + E.col(j)).normalized());
        normals.push_back((E.col(i) - E.col(j)).normalized());
      }
    for (const Eigen::Vector3d& n : normals) {
      std::vector<std::pair<double, std::size_t>> along;
      for (std::size_t t : members) along.push_back({centroids[t].dot(n), t});
      std::sort(along.begin(), along.end());
      for (int q = 1; q <= 7; ++q) {
        const std::size_t cut = along.size() * q / 8;
        std::vector<int> assign = base.assign;
        for (std::size_t i = cut; i < along.size(); ++i) assign[along[i].second] = k - 1;
        Grouping cand = fit_assignment(P, T, std::move(assign), k, spacing, &base.caps, g);
        if (cand.score < best.score) best = std::move(cand);
      }
    }
  }
  return best;
}

// Polish: move every triangle to the capsule it lies deepest in, refit; kept while the union
// shrinks (at most 10 rounds).
Grouping polish(const Points& P, const std::vector<std::array<int, 3>>& T, Grouping g, int k, double spacing) {
  for (int it = 0; it < 10; ++it) {
    std::vector<int> next(T.size());
    for (std::size_t t = 0; t < T.size(); ++t) {
      int bc = 0;
      double be = std::numeric_limits<double>::infinity();
      for (int c = 0; c < k; ++c) {
        const double e = excess(P, T[t], g.caps[c]);
        if (e < be) {
          be = e;
          bc = c;
        }
      }
      next[t] = bc;
    }
    if (next == g.assign) break;
    Grouping cand = fit_assignment(P, T, std::move(next), k, spacing);
    if (!(cand.score < g.score)) break;
    g = std::move(cand);
  }
  return g;
}

double round_to(double x, double grid) { return std::round(x / grid) * grid; }

}  // namespace

CapsuleFitResult fit_link_capsules(const std::vector<Eigen::Vector3d>& vertices,
                                   const std::vector<std::array<int, 3>>& triangles,
                                   const CapsuleFitOptions& opt) {
  if (vertices.empty() || triangles.empty()) throw std::invalid_argument("fit_link_capsules: empty mesh");
  if (opt.capsules < 1 || opt.capsules > 8)
    throw std::invalid_argument("fit_link_capsules: capsules must be 1..8, got " + std::to_string(opt.capsules));
  if (!(opt.allowance >= 0.0) || !std::isfinite(opt.allowance))
    throw std::invalid_argument("fit_link_capsules: allowance must be >= 0 m");
  if (!(opt.grid > 0.0) || !std::isfinite(opt.grid)) throw std::invalid_argument("fit_link_capsules: grid must be > 0 m");
  for (std::size_t i = 0; i < vertices.size(); ++i)
    if (!vertices[i].allFinite())
      throw std::invalid_argument("fit_link_capsules: vertex " + std::to_string(i) + " is not finite");
  const int nv = static_cast<int>(vertices.size());
  for (std::size_t t = 0; t < triangles.size(); ++t)
    for (int v : triangles[t])
      if (v < 0 || v >= nv)
        throw std::invalid_argument("fit_link_capsules: triangle " + std::to_string(t) + ": index out of range");
  const int k = opt.capsules;
  if (static_cast<std::size_t>(k) > triangles.size())
    throw std::invalid_argument("fit_link_capsules: more capsules than triangles");
  Points centroids(triangles.size());
  for (std::size_t t = 0; t < triangles.size(); ++t)
    centroids[t] = (vertices[triangles[t][0]] + vertices[triangles[t][1]] + vertices[triangles[t][2]]) / 3.0;
  // Candidates are ranked by their union volume on a grid of 1/kScoreCells of the mesh's extent.
  Eigen::Vector3d lo = vertices[0], hi = vertices[0];
  for (const auto& v : vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  const double spacing = std::max((hi - lo).maxCoeff(), 1e-9) / kScoreCells;
  // One capsule, then one more at a time: split a group, polish.
  Grouping best = fit_assignment(vertices, triangles, std::vector<int>(triangles.size(), 0), 1, spacing);
  for (int m = 2; m <= k; ++m)
    best = polish(vertices, triangles, best_split(vertices, triangles, centroids, best, m, spacing), m, spacing);
  // Round the endpoints, then size each radius on the rounded segment (the certificate).
  const auto groups = corner_groups(triangles, best.assign, k, vertices.size());
  CapsuleFitResult res;
  for (int c = 0; c < k; ++c) {
    LinkCapsule cap = best.caps[c];
    for (int i = 0; i < 3; ++i) {
      cap.a[i] = round_to(cap.a[i], opt.grid);
      cap.b[i] = round_to(cap.b[i], opt.grid);
    }
    double d = 0.0;
    for (int v : groups[c]) d = std::max(d, point_segment_distance(vertices[v], cap.a, cap.b));
    cap.radius = std::ceil((d + opt.allowance) / opt.grid) * opt.grid;
    while (cap.radius < d + opt.allowance) cap.radius += opt.grid;  // roundoff in the ceil
    res.capsules.push_back(cap);
  }
  // Largest first; the assignment follows.
  std::vector<int> order(k);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int x, int y) { return capsule_volume(res.capsules[x]) > capsule_volume(res.capsules[y]); });
  std::vector<int> rank(k);
  std::vector<LinkCapsule> sorted;
  for (int i = 0; i < k; ++i) {
    rank[order[i]] = i;
    sorted.push_back(res.capsules[order[i]]);
  }
  res.capsules = std::move(sorted);
  res.triangle_capsule.resize(triangles.size());
  for (std::size_t t = 0; t < triangles.size(); ++t) res.triangle_capsule[t] = rank[best.assign[t]];
  for (const LinkCapsule& c : res.capsules) res.volume_sum += capsule_volume(c);
  return res;
}

}  // namespace fg

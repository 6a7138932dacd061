#include "envelope/verify/verify_coverage.hpp"

#include <Eigen/Geometry>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <stdexcept>

#include "geometry/ray_superellipsoid.hpp"
#include "geometry/random_stream.hpp"
#include "geometry/union_find.hpp"

namespace fg {
namespace {

struct TriangleResult {
  bool certified = false;
  bool outside = false;  // some sample or edge point outside
  bool edge_gap = false;
  double area = 0.0;
  std::size_t samples = 0, samples_inside = 0;
  std::size_t tolerated = 0;  // points counted inside by the tolerance only
  double max_outside = 0.0;
  Eigen::Vector3d worst = Eigen::Vector3d::Zero();
  int nearest = -1;
};

struct Box {
  Eigen::Vector3d lo, hi;
};

}  // namespace

// Distance from p (outside s) to s along the ray towards its centre, in closed form: the
// surface point on that ray is c + (p - c) / level^(1/2n) (eq. 8 is homogeneous).
double centre_ray_distance(const Eigen::Vector3d& p, const SuperEllipsoid& s) {
  const double g = std::pow(s.level(p), 1.0 / (2.0 * s.exponent));
  return (p - s.center).norm() * (1.0 - 1.0 / g);
}

// Distance from p (outside s) to the solid s: the shorter of the centre ray and the ray along
// the inward gradient (each reaches a point of s, so this is an upper bound).
double superellipsoid_outside_distance(const Eigen::Vector3d& p, const SuperEllipsoid& s) {
  double d = centre_ray_distance(p, s);
  const Eigen::Vector3d g = s.gradient(p);
  if (g.norm() > 0.0) {
    const RayInterval r = intersect_ray_superellipsoid(s, p, -g.normalized());
    if (r.hit && r.t_enter >= 0.0) d = std::min(d, r.t_enter);
  }
  return d;
}

double outside_distance(const Eigen::Vector3d& p, const std::vector<SuperEllipsoid>& envelope, int* nearest) {
  double best = INFINITY;
  int best_j = -1;
  for (std::size_t j = 0; j < envelope.size(); ++j) {
    const SuperEllipsoid& s = envelope[j];
    if (s.sigma(p) <= 0.0) {
      if (nearest) *nearest = int(j);
      return 0.0;
    }
    const double d = superellipsoid_outside_distance(p, s);
    if (d < best) {
      best = d;
      best_j = int(j);
    }
  }
  if (nearest) *nearest = best_j;
  return best;
}

namespace {

// Each super-ellipsoid's bounding box, padded for rounding.
std::vector<Box> envelope_boxes(const std::vector<SuperEllipsoid>& envelope, double tolerance) {
  std::vector<Box> boxes(envelope.size());
  for (std::size_t j = 0; j < envelope.size(); ++j) {
    envelope[j].aabb(boxes[j].lo, boxes[j].hi);
    const double pad = 1e-9 * (1.0 + boxes[j].hi.cwiseAbs().maxCoeff()) + tolerance;
    boxes[j].lo.array() -= pad;
    boxes[j].hi.array() += pad;
  }
  return boxes;
}

// The check of one triangle A B C (index t): certified by its corners, else stratified samples
// and the exact inside intervals of its edges.
struct TriangleCheck {
  const std::vector<SuperEllipsoid>& envelope;
  const CoverageOptions& opt;
  const std::vector<Box>& boxes;
  const double spacing;
  const Eigen::Vector3d &A, &B, &C;
  TriangleResult R;
  std::vector<std::size_t> cand;  // the super-ellipsoids whose box meets the triangle's

  bool inside(const Eigen::Vector3d& p) {
    for (std::size_t j : cand)
      if (envelope[j].sigma(p) <= 0.0) return true;
    if (opt.tolerance > 0.0)
      for (std::size_t j : cand)
        if (superellipsoid_outside_distance(p, envelope[j]) <= opt.tolerance) {
          ++R.tolerated;
          return true;
        }
    return false;
  }

  // True when one candidate holds all three corners with the certify margin.
  bool certify() {
    const Eigen::Vector3d lo = A.cwiseMin(B).cwiseMin(C), hi = A.cwiseMax(B).cwiseMax(C);
    for (std::size_t j = 0; j < envelope.size(); ++j)
      if ((boxes[j].lo.array() <= hi.array()).all() && (lo.array() <= boxes[j].hi.array()).all()) cand.push_back(j);
    for (std::size_t j : cand) {
      const double m = -opt.certify_margin;
      if (envelope[j].sigma(A) <= m && envelope[j].sigma(B) <= m && envelope[j].sigma(C) <= m) return true;
    }
    return false;
  }

  void record_outside(const Eigen::Vector3d& p) {
    int nearest = -1;
    const double d = outside_distance(p, envelope, &nearest);
    R.outside = true;
    if (d > R.max_outside || R.nearest < 0) {
      R.max_outside = d;
      R.worst = p;
      R.nearest = nearest;
    }
  }

  // Stratified samples: one uniform point in each of k^2 congruent sub-triangles. Outside
  // samples are ranked by the cheap centre-ray distance (an upper bound of the outside
  // distance); only the few highest get the full outside_distance.
  void sample(std::size_t t) {
    constexpr std::size_t kRanked = 4;
    std::vector<std::pair<double, Eigen::Vector3d>> ranked;
    auto rank_outside = [&](const Eigen::Vector3d& p) {
      R.outside = true;
      double d = INFINITY;
      for (const auto& s : envelope) d = std::min(d, centre_ray_distance(p, s));
      if (ranked.size() < kRanked) {
        ranked.emplace_back(d, p);
      } else {
        auto lowest = std::min_element(ranked.begin(), ranked.end(),
                                       [](const auto& a, const auto& b) { return a.first < b.first; });
        if (d > lowest->first) *lowest = {d, p};
      }
    };
    const double longest = std::max({(B - A).norm(), (C - B).norm(), (A - C).norm()});
    const int k = std::clamp(int(std::ceil(longest / spacing)), opt.min_subdivisions, opt.max_subdivisions);
    std::mt19937_64 rng(RandomStream::mix(opt.seed ^ RandomStream::mix(std::uint64_t(t))));
    const Eigen::Vector3d eu = (B - A) / k, ev = (C - A) / k;
    auto grid = [&](int i, int j) -> Eigen::Vector3d { return A + i * eu + j * ev; };
    auto one = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& r) {
      const double s = std::sqrt(uniform01(rng())), r2 = uniform01(rng());
      const Eigen::Vector3d x = (1 - s) * p + s * (1 - r2) * q + s * r2 * r;
      ++R.samples;
      if (inside(x))
        ++R.samples_inside;
      else
        rank_outside(x);
    };
    for (int i = 0; i < k; ++i)
      for (int j = 0; i + j < k; ++j) {
        one(grid(i, j), grid(i + 1, j), grid(i, j + 1));
        if (i + j <= k - 2) one(grid(i + 1, j), grid(i + 1, j + 1), grid(i, j + 1));
      }
    for (const auto& [d, p] : ranked) record_outside(p);
  }

  // Edges: the exact inside intervals of the candidates must cover [0, 1].
  void check_edges() {
    const Eigen::Vector3d* V[3] = {&A, &B, &C};
    for (int e = 0; e < 3; ++e) {
      const Eigen::Vector3d& a = *V[e];
      const Eigen::Vector3d d = *V[(e + 1) % 3] - a;
      const double len = d.norm();
      if (!(len > 0)) continue;
      std::vector<std::pair<double, double>> iv;
      for (std::size_t j : cand) {
        const RayInterval r = intersect_ray_superellipsoid(envelope[j], a, d);
        if (r.hit && r.t_exit >= 0.0 && r.t_enter <= 1.0) iv.emplace_back(std::max(0.0, r.t_enter), std::min(1.0, r.t_exit));
      }
      std::sort(iv.begin(), iv.end());
      double reach = 0.0, gap_len = 0.0, gap_mid = 0.0;
      auto gap = [&](double from, double to) {
        if ((to - from) * len > opt.gap_tolerance && to - from > gap_len) {
          gap_len = to - from;
          gap_mid = 0.5 * (from + to);
        }
      };
      for (const auto& [s0, s1] : iv) {
        if (s0 > reach) gap(reach, s0);
        reach = std::max(reach, s1);
      }
      if (reach < 1.0) gap(reach, 1.0);
      if (gap_len > 0.0) {
        const Eigen::Vector3d p = a + gap_mid * d;
        if (!inside(p)) {
          R.edge_gap = true;
          record_outside(p);
        }
      }
    }
  }
};

// The totals over all triangles; uncovered: the triangles with a point outside, ascending.
CoverageResult summarise(const std::vector<TriangleResult>& tr, std::vector<std::size_t>& uncovered, double tolerance) {
  CoverageResult res;
  res.triangles = tr.size();
  double certified = 0.0, covered = 0.0;
  for (std::size_t t = 0; t < tr.size(); ++t) {
    const TriangleResult& R = tr[t];
    res.total_area += R.area;
    if (R.certified) {
      ++res.certified_triangles;
      certified += R.area;
      covered += R.area;
      continue;
    }
    ++res.sampled_triangles;
    res.samples += R.samples;
    res.samples_outside += R.samples - R.samples_inside;
    res.within_tolerance += R.tolerated;
    if (R.edge_gap) ++res.edge_gaps;
    covered += R.samples ? R.area * double(R.samples_inside) / double(R.samples) : R.area;
    if (R.outside) {
      uncovered.push_back(t);
      if (R.max_outside > res.worst_outside || res.worst_superellipsoid < 0) {
        res.worst_outside = R.max_outside;
        res.worst_point = R.worst;
        res.worst_superellipsoid = R.nearest;
      }
    }
  }
  res.uncovered_triangles = uncovered.size();
  res.complete = uncovered.empty();
  res.certified_fraction = res.total_area > 0 ? certified / res.total_area : 0.0;
  res.covered_fraction = res.total_area > 0 ? covered / res.total_area : 0.0;
  if (res.complete) res.covered_fraction = 1.0;
  res.tolerance = tolerance;
  return res;
}

// Regions: uncovered triangles joined through shared vertices, worst first.
std::vector<UncoveredRegion> uncovered_regions(const TriangleMesh& mesh, const std::vector<TriangleResult>& tr,
                                               const std::vector<std::size_t>& uncovered, const CoverageOptions& opt) {
  UnionFind uf(uncovered.size());
  std::map<int, std::size_t> owner;  // vertex -> first uncovered triangle (position in uncovered)
  for (std::size_t i = 0; i < uncovered.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      auto [it, fresh] = owner.emplace(mesh.triangles[uncovered[i]][k], i);
      if (!fresh) uf.attach(i, it->second);
    }
  std::map<std::size_t, UncoveredRegion> regions;  // keyed by root: ordered
  std::map<std::size_t, double> weight;
  for (std::size_t i = 0; i < uncovered.size(); ++i) {
    const std::size_t t = uncovered[i];
    const TriangleResult& R = tr[t];
    UncoveredRegion& g = regions[uf.find(i)];
    if (g.triangles.size() < opt.max_region_triangles) g.triangles.push_back(t);
    ++g.triangle_count;
    const Eigen::Vector3d c = (mesh.vertices[std::size_t(mesh.triangles[t][0])] + mesh.vertices[std::size_t(mesh.triangles[t][1])] +
                               mesh.vertices[std::size_t(mesh.triangles[t][2])]) / 3.0;
    const double w = std::max(R.area, 1e-300);
    g.centroid += w * c;
    g.area_outside += R.samples ? R.area * double(R.samples - R.samples_inside) / double(R.samples) : 0.0;
    g.worst_point = (R.max_outside > g.max_outside || g.triangle_count == 1) ? R.worst : g.worst_point;
    g.max_outside = std::max(g.max_outside, R.max_outside);
    weight[uf.find(i)] += w;
  }
  std::vector<UncoveredRegion> out;
  for (auto& [root, g] : regions) {
    g.centroid /= weight[root];
    out.push_back(std::move(g));
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const UncoveredRegion& a, const UncoveredRegion& b) { return a.max_outside > b.max_outside; });
  return out;
}

}  // namespace

CoverageResult verify_coverage(const TriangleMesh& mesh, const std::vector<SuperEllipsoid>& envelope,
                               const CoverageOptions& opt) {
  if (mesh.triangles.empty()) throw std::invalid_argument("verify_coverage: mesh has no triangles");
  if (envelope.empty()) throw std::invalid_argument("verify_coverage: envelope has no super-ellipsoids");
  if (!(std::isfinite(opt.tolerance) && opt.tolerance >= 0.0))
    throw std::invalid_argument("verify_coverage: tolerance must be a finite number >= 0");
  double area = 0.0;
  for (const auto& t : mesh.triangles)
    area += 0.5 * (mesh.vertices[std::size_t(t[1])] - mesh.vertices[std::size_t(t[0])])
                      .cross(mesh.vertices[std::size_t(t[2])] - mesh.vertices[std::size_t(t[0])])
                      .norm();
  const double spacing = opt.sample_spacing > 0 ? opt.sample_spacing : std::sqrt(area / double(opt.auto_samples));
  const std::vector<Box> boxes = envelope_boxes(envelope, opt.tolerance);

  std::vector<TriangleResult> tr(mesh.triangles.size());
  tbb::parallel_for(std::size_t(0), mesh.triangles.size(), [&](std::size_t t) {
    TriangleCheck check{envelope, opt, boxes, spacing, mesh.vertices[std::size_t(mesh.triangles[t][0])],
                        mesh.vertices[std::size_t(mesh.triangles[t][1])],
                        mesh.vertices[std::size_t(mesh.triangles[t][2])], {}, {}};
    check.R.area = 0.5 * (check.B - check.A).cross(check.C - check.A).norm();
    if (check.certify()) {
      check.R.certified = true;
    } else {
      check.sample(t);
      check.check_edges();
    }
    tr[t] = check.R;
  });

  std::vector<std::size_t> uncovered;
  CoverageResult res = summarise(tr, uncovered, opt.tolerance);
  res.regions = uncovered_regions(mesh, tr, uncovered, opt);
  res.region_count = res.regions.size();
  if (res.regions.size() > opt.max_regions) res.regions.resize(opt.max_regions);
  return res;
}

}  // namespace fg

#include "envelope/verify/free_space.hpp"

#include <Eigen/Geometry>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <stdexcept>

#include "geometry/clearance.hpp"
#include "envelope/verify/embree_scene.hpp"
#include "envelope/verify/passages.hpp"
#include "geometry/union_find.hpp"

namespace fg {
namespace {

// Linear interpolation between order statistics; v sorted.
double quantile(const std::vector<double>& v, double q) {
  if (v.empty()) return 0.0;
  const double x = q * double(v.size() - 1);
  const std::size_t i = std::size_t(std::floor(x));
  const double f = x - double(i);
  return i + 1 < v.size() ? v[i] + f * (v[i + 1] - v[i]) : v[i];
}

}  // namespace

std::vector<std::size_t> mesh_components_by_triangle(const TriangleMesh& mesh, std::size_t* count) {
  UnionFind uf(mesh.vertices.size());
  for (const auto& t : mesh.triangles)
    for (int k = 1; k < 3; ++k) uf.unite(std::size_t(t[0]), std::size_t(t[k]));
  std::map<std::size_t, std::size_t> label;  // root -> blade, numbered by first triangle
  std::vector<std::size_t> out(mesh.triangles.size());
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const std::size_t r = uf.find(std::size_t(mesh.triangles[i][0]));
    auto it = label.emplace(r, label.size()).first;
    out[i] = it->second;
  }
  if (count) *count = label.size();
  return out;
}

namespace {

// The blade of each super-ellipsoid: the one most of the vertices it holds belong to, else the
// blade of the vertex nearest its centre.
std::vector<std::size_t> superellipsoid_blades(const TriangleMesh& mesh, const std::vector<SuperEllipsoid>& envelope,
                                               const std::vector<std::size_t>& vblade, std::size_t nb) {
  std::vector<std::size_t> out(envelope.size(), 0);
  for (std::size_t j = 0; j < envelope.size(); ++j) {
    std::vector<std::size_t> count(nb, 0);
    double nearest = INFINITY;
    std::size_t nearest_blade = 0;
    for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
      if (envelope[j].sigma(mesh.vertices[v]) <= 0.0) ++count[vblade[v]];
      const double d = (mesh.vertices[v] - envelope[j].center).squaredNorm();
      if (d < nearest) {
        nearest = d;
        nearest_blade = vblade[v];
      }
    }
    const auto best = std::max_element(count.begin(), count.end());
    out[j] = *best > 0 ? std::size_t(best - count.begin()) : nearest_blade;
  }
  return out;
}

struct RaySample {
  bool crossed = false;
  std::size_t a = 0, b = 0;
  double true_gap = 0, free_gap = 0;
  Eigen::Vector3d from = Eigen::Vector3d::Zero(), to = Eigen::Vector3d::Zero();
};

using PairSet = std::map<std::pair<std::size_t, std::size_t>, Passage>;

// Rays along the outward normal from evenly strided triangles of each blade to the next blade:
// the true gap and the part of it outside the envelope.
std::vector<RaySample> passage_rays(const TriangleMesh& mesh, const std::vector<SuperEllipsoid>& envelope,
                                    const std::vector<std::size_t>& blade, const std::vector<double>& bvol,
                                    std::size_t nb, const PairSet& neighbours, const FreeSpaceOptions& opt) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (const auto& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double diag = (hi - lo).norm();
  const double max_gap = opt.max_gap > 0 ? opt.max_gap : diag;
  const RayScene scene(&mesh, &envelope);
  std::vector<std::vector<std::size_t>> per_blade(nb);
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) per_blade[blade[i]].push_back(i);
  std::vector<std::size_t> origins;
  for (const auto& tris : per_blade) {
    const std::size_t m = std::max<std::size_t>(1, opt.max_rays_per_blade);
    const std::size_t stride = (tris.size() + m - 1) / m;
    for (std::size_t k = 0; k < tris.size(); k += std::max<std::size_t>(1, stride)) origins.push_back(tris[k]);
  }
  std::vector<RaySample> samples(origins.size());
  tbb::parallel_for(std::size_t(0), origins.size(), [&](std::size_t k) {
    const std::size_t t = origins[k];
    const auto& tri = mesh.triangles[t];
    const Eigen::Vector3d& A = mesh.vertices[std::size_t(tri[0])];
    const Eigen::Vector3d& B = mesh.vertices[std::size_t(tri[1])];
    const Eigen::Vector3d& C = mesh.vertices[std::size_t(tri[2])];
    Eigen::Vector3d n = (B - A).cross(C - A);
    if (!(n.norm() > 0)) return;
    n.normalize();
    if (bvol[blade[t]] < 0) n = -n;
    const Eigen::Vector3d o = (A + B + C) / 3.0;
    const SceneHit h = scene.first_hit(o, n, 1e-9 * diag, max_gap, RayScene::Target::mesh);
    if (h.kind != SceneHit::Kind::mesh || blade[h.primitive] == blade[t]) return;
    const std::pair<std::size_t, std::size_t> key{std::min(blade[t], blade[h.primitive]), std::max(blade[t], blade[h.primitive])};
    if (!neighbours.count(key)) return;  // across a blade's end to a farther one: not a passage
    std::vector<SceneInterval> iv;
    scene.envelope_intervals(o, n, 0.0, h.t, iv);
    RaySample& s = samples[k];
    s.crossed = true;
    s.a = std::min(blade[t], blade[h.primitive]);
    s.b = std::max(blade[t], blade[h.primitive]);
    s.true_gap = h.t;
    s.free_gap = std::max(0.0, h.t - union_length(iv, 0.0, h.t));
    s.from = o;
    s.to = o + h.t * n;
  });
  return samples;
}

// The statistics of the rays per pair of blades, by pair.
std::vector<PassageStats> passage_stats(const std::vector<RaySample>& samples, const PairSet& neighbours) {
  std::map<std::pair<std::size_t, std::size_t>, std::pair<std::vector<double>, std::vector<double>>> by_pair;
  for (const auto& s : samples) {
    if (!s.crossed) continue;
    auto& [free, ratio] = by_pair[{s.a, s.b}];
    free.push_back(s.free_gap);
    ratio.push_back(s.true_gap > 0 ? s.free_gap / s.true_gap : 0.0);
  }
  std::map<std::pair<std::size_t, std::size_t>, std::vector<double>> truth;
  std::map<std::pair<std::size_t, std::size_t>, const RaySample*> least_free;
  for (const auto& s : samples)
    if (s.crossed) {
      truth[{s.a, s.b}].push_back(s.true_gap);
      const RaySample*& l = least_free[{s.a, s.b}];
      if (!l || s.free_gap < l->free_gap) l = &s;
    }
  std::vector<PassageStats> out;
  for (auto& [key, fr] : by_pair) {
    auto& [free, ratio] = fr;
    auto& tg = truth[key];
    std::sort(free.begin(), free.end());
    std::sort(ratio.begin(), ratio.end());
    std::sort(tg.begin(), tg.end());
    PassageStats p;
    p.blade_a = key.first;
    p.blade_b = key.second;
    p.rays = free.size();
    p.true_min = tg.front();
    p.true_median = quantile(tg, 0.5);
    p.free_min = free.front();
    p.free_p5 = quantile(free, 0.05);
    p.free_median = quantile(free, 0.5);
    p.ratio_min = ratio.front();
    p.ratio_p5 = quantile(ratio, 0.05);
    p.ratio_median = quantile(ratio, 0.5);
    p.free_min_from = least_free[key]->from;
    p.free_min_to = least_free[key]->to;
    const Passage& n = neighbours.at(key);
    p.narrowest_a = n.narrowest_a;
    p.narrowest_b = n.narrowest_b;
    p.narrowest_width = n.width;
    p.narrowest_envelope_gap = n.envelope_gap;
    out.push_back(p);
  }
  return out;
}

// Exact clearance between super-ellipsoids of different blades: the smallest per pair of blades.
void blade_clearances(const std::vector<SuperEllipsoid>& envelope, FreeSpaceResult& res) {
  std::map<std::pair<std::size_t, std::size_t>, BladeClearance> best;
  for (std::size_t i = 0; i < envelope.size(); ++i)
    for (std::size_t j = i + 1; j < envelope.size(); ++j) {
      std::size_t a = res.superellipsoid_blade[i], b = res.superellipsoid_blade[j];
      if (a == b) continue;
      const bool swapped = a > b;
      if (swapped) std::swap(a, b);
      const ClearanceResult c = superellipsoid_clearance(envelope[i], envelope[j]);
      auto it = best.find({a, b});
      if (it == best.end() || c.distance < it->second.distance) {
        BladeClearance bc;
        bc.blade_a = a;
        bc.blade_b = b;
        bc.superellipsoid_a = swapped ? j : i;
        bc.superellipsoid_b = swapped ? i : j;
        bc.distance = c.distance;
        bc.intersecting = c.status == ClearanceResult::Status::intersecting;
        best[{a, b}] = bc;
      }
    }
  for (const auto& [key, bc] : best) {
    if (!res.has_clearance || bc.distance < res.min_clearance) res.min_clearance = bc.distance;
    res.has_clearance = true;
    res.clearances.push_back(bc);
  }
}

}  // namespace

FreeSpaceResult measure_free_space(const TriangleMesh& mesh, const std::vector<SuperEllipsoid>& envelope,
                                   const FreeSpaceOptions& opt) {
  if (mesh.triangles.empty()) throw std::invalid_argument("measure_free_space: mesh has no triangles");
  if (envelope.empty()) throw std::invalid_argument("measure_free_space: envelope has no super-ellipsoids");
  FreeSpaceResult res;
  const std::vector<std::size_t> blade = mesh_components_by_triangle(mesh, &res.blades);
  const std::size_t nb = res.blades;

  // Blade of each vertex, orientation of each blade.
  std::vector<std::size_t> vblade(mesh.vertices.size(), 0);
  std::vector<double> bvol(nb, 0.0);
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& t = mesh.triangles[i];
    for (int k = 0; k < 3; ++k) vblade[std::size_t(t[k])] = blade[i];
    bvol[blade[i]] += mesh.vertices[std::size_t(t[0])].dot(mesh.vertices[std::size_t(t[1])].cross(mesh.vertices[std::size_t(t[2])]));
  }
  res.superellipsoid_blade = superellipsoid_blades(mesh, envelope, vblade, nb);
  if (nb >= 2) {
    PairSet neighbours;
    for (const Passage& p : measure_passages(mesh, envelope).passages) neighbours[{p.blade_a, p.blade_b}] = p;
    res.passages = passage_stats(passage_rays(mesh, envelope, blade, bvol, nb, neighbours, opt), neighbours);
  }
  blade_clearances(envelope, res);
  return res;
}

}  // namespace fg

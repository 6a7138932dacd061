#include "envelope/verify/passages.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "envelope/verify/distance_query.hpp"
#include "envelope/verify/embree_scene.hpp"
#include "envelope/verify/free_space.hpp"
#include "envelope/verify/mesh_distance.hpp"

namespace fg {
namespace {

struct Blade {
  std::vector<std::size_t> triangles;
  std::vector<std::size_t> vertices;
  double longest_edge = 0.0;
};

Eigen::Vector3d closest_on(const TriangleMesh& mesh, const Blade& b, const Eigen::Vector3d& p) {
  return mesh_distance(mesh, p, p, &b.triangles).on_mesh;
}

// The triangles of b with a centroid within r + b's longest edge of c (a superset of those
// within r of c), or all of b when that leaves none.
Blade near(const TriangleMesh& mesh, const Blade& b, const Eigen::Vector3d& c, double r) {
  Blade out;
  const double reach = r + b.longest_edge;
  for (std::size_t t : b.triangles) {
    const auto& tri = mesh.triangles[t];
    const Eigen::Vector3d g = (mesh.vertices[std::size_t(tri[0])] + mesh.vertices[std::size_t(tri[1])] +
                               mesh.vertices[std::size_t(tri[2])]) /
                              3.0;
    if ((g - c).norm() <= reach) out.triangles.push_back(t);
  }
  return out.triangles.empty() ? b : out;
}

// The closest pair of points of blades a and b (header: alternating from the closest vertex pairs).
void narrowest_gap(const TriangleMesh& mesh, const Blade& a, const Blade& b, Eigen::Vector3d& pa,
                   Eigen::Vector3d& pb) {
  constexpr std::size_t kStarts = 8;
  // Vertex pairs by brute force, pruned: along the direction between the blades' vertex means a
  // pair is at least as far apart as its projections, so only b's vertices whose projection is
  // within the current 8th-best distance of the a vertex's are compared (the same pairs win).
  Eigen::Vector3d ma = Eigen::Vector3d::Zero(), mb = Eigen::Vector3d::Zero();
  for (std::size_t i : a.vertices) ma += mesh.vertices[i];
  for (std::size_t j : b.vertices) mb += mesh.vertices[j];
  Eigen::Vector3d dir = mb / double(b.vertices.size()) - ma / double(a.vertices.size());
  dir = dir.norm() > 0 ? Eigen::Vector3d(dir.normalized()) : Eigen::Vector3d::UnitX();
  std::vector<std::pair<double, std::size_t>> proj_b, proj_a;
  for (std::size_t j : b.vertices) proj_b.emplace_back(dir.dot(mesh.vertices[j]), j);
  for (std::size_t i : a.vertices) proj_a.emplace_back(dir.dot(mesh.vertices[i]), i);
  std::sort(proj_b.begin(), proj_b.end());
  std::sort(proj_a.begin(), proj_a.end(), [](const auto& x, const auto& y) {
    return x.first > y.first || (x.first == y.first && x.second < y.second);
  });
  std::vector<std::pair<double, std::pair<std::size_t, std::size_t>>> best;  // kept sorted, at most kStarts
  for (const auto& [pi, i] : proj_a) {
    const double r = best.size() < kStarts ? INFINITY : std::sqrt(best.back().first);
    double di = INFINITY;
    std::size_t bj = 0;
    auto lo = std::lower_bound(proj_b.begin(), proj_b.end(), std::make_pair(pi - r, std::size_t(0)));
    for (auto it = lo; it != proj_b.end() && it->first <= pi + r; ++it) {
      const double d = (mesh.vertices[i] - mesh.vertices[it->second]).squaredNorm();
      if (d < di || (d == di && it->second < bj)) di = d, bj = it->second;
    }
    if (di < INFINITY && (best.size() < kStarts || di < best.back().first)) {
      best.push_back({di, {i, bj}});
      std::sort(best.begin(), best.end());
      if (best.size() > kStarts) best.pop_back();
    }
  }
  double gap = INFINITY;
  for (const auto& [d, ij] : best) {
    // The rounds run on the triangles near the start (centroid within 4 d0 + the longest edge:
    // a triangle farther off cannot hold a closer point), the last one on the whole blades.
    const double d0 = std::sqrt(d);
    const Blade la = near(mesh, a, mesh.vertices[ij.first], 4.0 * d0),
                lb = near(mesh, b, mesh.vertices[ij.second], 4.0 * d0);
    Eigen::Vector3d x = mesh.vertices[ij.first], y = closest_on(mesh, lb, x);
    for (int round = 0; round < 20; ++round) {
      const Eigen::Vector3d x2 = closest_on(mesh, la, y), y2 = closest_on(mesh, lb, x2);
      const double moved = std::max((x2 - x).norm(), (y2 - y).norm());
      x = x2, y = y2;
      if (moved <= 1e-12) break;
    }
    x = closest_on(mesh, a, y);
    y = closest_on(mesh, b, x);
    if ((y - x).norm() < gap) gap = (y - x).norm(), pa = x, pb = y;
  }
}

// Length of [p, q] outside every super-ellipsoid (the whole length without an envelope).
double free_length(const RayScene& scene, bool has_envelope, const Eigen::Vector3d& p,
                   const Eigen::Vector3d& q) {
  const double len = (q - p).norm();
  if (!has_envelope || !(len > 0)) return len;
  std::vector<SceneInterval> iv;
  scene.envelope_intervals(p, q - p, 0.0, 1.0, iv);
  return len * std::max(0.0, 1.0 - union_length(iv, 0.0, 1.0));
}

// True when a blade other than a and b has a point inside the ball with diameter [p, q].
bool blocked(const TriangleMesh& mesh, const std::vector<Blade>& blades, std::size_t a, std::size_t b,
             const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
  const Eigen::Vector3d m = 0.5 * (p + q);
  const double r = 0.5 * (q - p).norm();
  for (std::size_t c = 0; c < blades.size(); ++c)
    if (c != a && c != b && mesh_distance(mesh, m, m, &blades[c].triangles).distance < r) return true;
  return false;
}

Eigen::Vector3d centreline_axis(const TriangleMesh& mesh, const Blade& a, const Blade& b,
                                const Eigen::Vector3d& u, const Eigen::Vector3d& given) {
  Eigen::Vector3d e = given;
  if (!(e.norm() > 0)) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    std::size_t n = 0;
    for (const Blade* bl : {&a, &b})
      for (std::size_t v : bl->vertices) mean += mesh.vertices[v], ++n;
    mean /= double(n);
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const Blade* bl : {&a, &b})
      for (std::size_t v : bl->vertices) {
        Eigen::Vector3d x = mesh.vertices[v] - mean;
        x -= x.dot(u) * u;
        cov += x * x.transpose();
      }
    e = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(2);
  }
  e -= e.dot(u) * u;
  if (!(e.norm() > 1e-9)) e = u.unitOrthogonal();
  e.normalize();
  // A fixed sign: the largest component positive, so the order does not depend on the solver.
  Eigen::Index k;
  e.cwiseAbs().maxCoeff(&k);
  return e[k] < 0 ? Eigen::Vector3d(-e) : e;
}

// The point of the line through m along the in-plane gap direction (closest points' difference,
// made orthogonal to e) equidistant from both blades: the root of |x - a| - |x - b|, bracketed
// by the two closest points and refined by regula falsi (Illinois) to 1e-12 m.
Eigen::Vector3d equidistant(const TriangleMesh& mesh, const Blade& a, const Blade& b,
                            const Eigen::Vector3d& m, const Eigen::Vector3d& e, Eigen::Vector3d& on_a,
                            Eigen::Vector3d& on_b) {
  Eigen::Vector3d g = on_b - on_a;
  g -= g.dot(e) * e;
  const double w = g.norm();
  if (!(w > 0)) return m;
  g /= w;
  auto f = [&](double t, Eigen::Vector3d& qa, Eigen::Vector3d& qb) {
    const Eigen::Vector3d x = m + t * g;
    qa = closest_on(mesh, a, x), qb = closest_on(mesh, b, x);
    return (x - qa).norm() - (x - qb).norm();
  };
  Eigen::Vector3d qa, qb, ra, rb;
  double t0 = -0.5 * w, t1 = 0.5 * w, f0 = f(t0, qa, qb), f1 = f(t1, ra, rb);
  if (!(f0 < 0 && f1 > 0)) return m;
  int side = 0;
  double t = 0.0;
  for (int it = 0; it < 60 && t1 - t0 > 1e-12; ++it) {
    t = (t0 * f1 - t1 * f0) / (f1 - f0);
    const double ft = f(t, qa, qb);
    if (ft == 0.0) break;
    if (ft < 0) {
      t0 = t, f0 = ft;
      if (side == -1) f1 *= 0.5;
      side = -1;
    } else {
      t1 = t, f1 = ft;
      if (side == 1) f0 *= 0.5;
      side = 1;
    }
    if (std::abs(ft) <= 1e-12) break;
  }
  on_a = qa, on_b = qb;
  return m + t * g;
}

void centreline(const TriangleMesh& mesh, const Blade& a, const Blade& b,
                const std::vector<SuperEllipsoid>& env, const RayScene& scene, int stations, Passage& p) {
  const Eigen::Vector3d m0 = 0.5 * (p.narrowest_a + p.narrowest_b);
  double lo = -INFINITY, hi = INFINITY;
  for (const Blade* bl : {&a, &b}) {
    double l = INFINITY, h = -INFINITY;
    for (std::size_t v : bl->vertices) {
      const double s = (mesh.vertices[v] - m0).dot(p.axis);
      l = std::min(l, s), h = std::max(h, s);
    }
    lo = std::max(lo, l), hi = std::min(hi, h);
  }
  if (!(hi > lo)) return;
  struct Station {
    CentrelinePoint c;
    bool inside = false;
  };
  std::vector<Station> st(static_cast<std::size_t>(stations));
  const double step = (hi - lo) / stations;
  // March outwards from the narrowest gap's station in both directions, each station starting
  // from its neighbour's point.
  const int k0 = std::clamp(int(std::floor(-lo / step)), 0, stations - 1);
  auto solve = [&](int k, Eigen::Vector3d m) {
    const double s = lo + (k + 0.5) * step;
    Station& S = st[std::size_t(k)];
    for (int round = 0; round < 8; ++round) {
      m += (s - (m - m0).dot(p.axis)) * p.axis;
      S.c.on_a = closest_on(mesh, a, m);
      S.c.on_b = closest_on(mesh, b, m);
      m = 0.5 * (S.c.on_a + S.c.on_b);
    }
    m += (s - (m - m0).dot(p.axis)) * p.axis;
    m = equidistant(mesh, a, b, m, p.axis, S.c.on_a, S.c.on_b);
    S.c.point = m;
    const Eigen::Vector3d da = S.c.on_a - m, db = S.c.on_b - m;
    S.c.width = da.norm() + db.norm();
    S.c.clearance = std::min(da.norm(), db.norm());
    S.inside = da.dot(db) < -0.5 * da.norm() * db.norm();
    return m;
  };
  Eigen::Vector3d m = solve(k0, m0);
  for (int k = k0 + 1; k < stations && st[std::size_t(k - 1)].inside; ++k) m = solve(k, m);
  m = st[std::size_t(k0)].c.point;
  for (int k = k0 - 1; k >= 0 && st[std::size_t(k + 1)].inside; --k) m = solve(k, m);
  if (!st[std::size_t(k0)].inside) return;
  int first = k0, last = k0;
  while (first > 0 && st[std::size_t(first - 1)].inside) --first;
  while (last + 1 < stations && st[std::size_t(last + 1)].inside) ++last;
  for (int k = first; k <= last; ++k) {
    CentrelinePoint c = st[std::size_t(k)].c;
    c.envelope_width = free_length(scene, !env.empty(), c.on_a, c.on_b);
    double d = INFINITY;
    for (const SuperEllipsoid& s : env)
      d = std::min(d, superellipsoid_distance(s, c.point, c.point).lower_bound);
    c.envelope_clearance = env.empty() ? 0.0 : d;
    p.centreline.push_back(c);
  }
}

}  // namespace

PassagesResult measure_passages(const TriangleMesh& mesh, const std::vector<SuperEllipsoid>& envelope,
                                const PassageOptions& opt) {
  if (mesh.triangles.empty()) throw std::invalid_argument("measure_passages: mesh has no triangles");
  PassagesResult res;
  const std::vector<std::size_t> blade = mesh_components_by_triangle(mesh, &res.blades);
  std::vector<Blade> blades(res.blades);
  std::vector<int> seen(mesh.vertices.size(), -1);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    Blade& b = blades[blade[t]];
    b.triangles.push_back(t);
    for (int k = 0; k < 3; ++k) {
      const std::size_t v = std::size_t(mesh.triangles[t][k]),
                        w = std::size_t(mesh.triangles[t][(k + 1) % 3]);
      if (seen[v] < 0) seen[v] = int(blade[t]), b.vertices.push_back(v);
      b.longest_edge = std::max(b.longest_edge, (mesh.vertices[v] - mesh.vertices[w]).norm());
    }
  }
  if (res.blades < 2) return res;
  const RayScene scene(&mesh, envelope.empty() ? nullptr : &envelope);
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t a = 0; a < res.blades; ++a)
    for (std::size_t b = a + 1; b < res.blades; ++b) pairs.emplace_back(a, b);
  std::vector<std::optional<Passage>> found(pairs.size());
  // Pairs are independent: each is computed alone, in any order, with the same result.
  tbb::parallel_for(std::size_t(0), pairs.size(), [&](std::size_t k) {
    const auto [a, b] = pairs[k];
    Passage p;
    p.blade_a = a;
    p.blade_b = b;
    narrowest_gap(mesh, blades[a], blades[b], p.narrowest_a, p.narrowest_b);
    if (blocked(mesh, blades, a, b, p.narrowest_a, p.narrowest_b)) return;
    p.width = (p.narrowest_b - p.narrowest_a).norm();
    p.envelope_gap = free_length(scene, !envelope.empty(), p.narrowest_a, p.narrowest_b);
    const Eigen::Vector3d u =
        p.width > 0 ? Eigen::Vector3d((p.narrowest_b - p.narrowest_a) / p.width) : Eigen::Vector3d::UnitX();
    p.axis = centreline_axis(mesh, blades[a], blades[b], u, opt.axis);
    if (opt.centreline_stations > 0)
      centreline(mesh, blades[a], blades[b], envelope, scene, opt.centreline_stations, p);
    found[k] = std::move(p);
  });
  for (auto& p : found)
    if (p) res.passages.push_back(std::move(*p));
  return res;
}

}  // namespace fg

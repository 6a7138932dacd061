#include "envelope/fit/convex_hull.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace fg {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Vec = Eigen::Vector3d;

// Lexicographic (x, y, z) with operator== on doubles (so -0.0 equals 0.0, as std::map did).
bool less_xyz(const Vec& a, const Vec& b) {
  if (a.x() != b.x()) return a.x() < b.x();
  if (a.y() != b.y()) return a.y() < b.y();
  return a.z() < b.z();
}
bool same_xyz(const Vec& a, const Vec& b) { return a.x() == b.x() && a.y() == b.y() && a.z() == b.z(); }

// The indices `idx` with exact duplicates removed (the lowest index of each group kept), sorted
// lexicographically by coordinates (sorted as contiguous records: no indirection per compare).
std::vector<int> unique_points(const std::vector<Vec>& points, const std::vector<int>& idx) {
  struct Rec {
    double x, y, z;
    int i;
  };
  std::vector<Rec> r;
  r.reserve(idx.size());
  for (int i : idx) r.push_back({points[i].x(), points[i].y(), points[i].z(), i});
  std::sort(r.begin(), r.end(), [](const Rec& a, const Rec& b) {
    if (a.x != b.x) return a.x < b.x;
    if (a.y != b.y) return a.y < b.y;
    if (a.z != b.z) return a.z < b.z;
    return a.i < b.i;
  });
  std::vector<int> out;
  out.reserve(r.size());
  for (std::size_t k = 0; k < r.size(); ++k)
    if (k == 0 || !(r[k].x == r[k - 1].x && r[k].y == r[k - 1].y && r[k].z == r[k - 1].z))
      out.push_back(r[k].i);
  return out;
}

// The extreme points of the cloud along 24 directions (both signs), duplicates removed.
// Directions whitened by the cloud's covariance (d = V L^-1/2 u for u on a fixed set): hull
// vertices are affine invariant, so a thin sheet gets as good an inner polytope as a ball.
std::vector<int> extreme_points(const std::vector<Vec>& points, const Vec& mean) {
  const std::size_t m = points.size();
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const Vec& p : points) C.noalias() += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  const Vec lam = es.eigenvalues().cwiseMax(1e-12 * std::max(es.eigenvalues()[2], 1e-300));
  const Eigen::Matrix3d Wt = es.eigenvectors() * lam.cwiseSqrt().cwiseInverse().asDiagonal();
  static const std::vector<Vec> base = [] {
    std::vector<Vec> b;
    const int n = 24;
    for (int i = 0; i < n; ++i) {  // Fibonacci points on the upper hemisphere
      const double z = (i + 0.5) / n, r = std::sqrt(1 - z * z), phi = i * 2.399963229728653;
      b.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
    }
    return b;
  }();
  const std::size_t nd = base.size();
  std::vector<Vec> dirs(nd);
  for (std::size_t d = 0; d < nd; ++d) dirs[d] = Wt * base[d];
  std::vector<int> lo(nd, 0), hi(nd, 0);
  std::vector<double> vlo(nd), vhi(nd);
  for (std::size_t d = 0; d < nd; ++d) vlo[d] = vhi[d] = dirs[d].dot(points[0]);
  for (std::size_t i = 1; i < m; ++i) {
    const Vec& p = points[i];
    for (std::size_t d = 0; d < nd; ++d) {
      const double v = dirs[d].dot(p);
      if (v < vlo[d]) vlo[d] = v, lo[d] = static_cast<int>(i);
      if (v > vhi[d]) vhi[d] = v, hi[d] = static_cast<int>(i);
    }
  }
  std::vector<int> q(lo.begin(), lo.end());
  q.insert(q.end(), hi.begin(), hi.end());
  return unique_points(points, q);
}

// Face planes of P, inside iff n . x < rhs = d - margin.
struct InnerPlanes {
  std::vector<double> nx, ny, nz, rhs;
};

// The planes of P = hull(points[q]) (CGAL, exact); false when P has no interior or a plane
// cannot be trusted (then nothing is filtered). bmin, bmax: the cloud's bounding box.
bool inner_planes(const std::vector<Vec>& points, const std::vector<int>& q, const Vec& bmin, const Vec& bmax,
                  InnerPlanes& pl) {
  std::vector<Point> Q;
  for (int i : q) Q.emplace_back(points[i].x(), points[i].y(), points[i].z());
  // P must have an interior: four of Q not coplanar (exact predicates; Q's points are distinct,
  // so if none is off the line Q0 Q1, or off the plane Q0 Q1 Qb, none is anywhere).
  bool solid = false;
  std::size_t b = 2;
  while (b < Q.size() && CGAL::collinear(Q[0], Q[1], Q[b])) ++b;
  for (std::size_t c = b + 1; c < Q.size() && !solid; ++c)
    solid = CGAL::orientation(Q[0], Q[1], Q[b], Q[c]) != CGAL::COPLANAR;
  if (!solid) return false;
  CGAL::Surface_mesh<Point> mesh;
  CGAL::convex_hull_3(Q.begin(), Q.end(), mesh);
  // Face planes n . x <= d, outward; computed value s = fl(n . x) - fl(n . a) with n =
  // fl((b - a) x (c - a)). Its error against the exact n_exact . (x - a) is below
  // 27 eps E1 E2 D + 7 eps |n|_1 X (E1, E2 the max-norms of b - a, c - a; D the bounding box's
  // largest extent, X its largest absolute coordinate; eps = 2^-53), so margin =
  // 1e-13 (E1 E2 D + |n|_1 X) is more than 30 times that bound: a point with s < -margin is
  // strictly inside in exact arithmetic.
  const double D = (bmax - bmin).maxCoeff();
  const double X = std::max(bmin.cwiseAbs().maxCoeff(), bmax.cwiseAbs().maxCoeff());
  // Far from under- or overflow, so the relative error bounds below hold.
  if (!(D > 1e-100) || !(X < 1e100)) return false;
  const Vec centroid = [&] {
    Vec c = Vec::Zero();
    for (int i : q) c += points[i];
    return Vec(c / static_cast<double>(q.size()));
  }();
  for (auto f : mesh.faces()) {
    std::array<Vec, 3> v;
    int k = 0;
    for (auto vd : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
      if (k == 3) return false;  // not a triangle: never from convex_hull_3, but stay safe
      const Point& p = mesh.point(vd);
      v[k++] = Vec(p.x(), p.y(), p.z());
    }
    if (k != 3) return false;
    const Vec e1 = v[1] - v[0], e2 = v[2] - v[0];
    Vec n = e1.cross(e2);
    double d = n.dot(v[0]);
    const double margin =
        1e-13 * (e1.cwiseAbs().maxCoeff() * e2.cwiseAbs().maxCoeff() * D + n.cwiseAbs().sum() * X);
    // Orientation from Q's centroid (strictly inside P): flip if it is on the positive side;
    // if it is not clearly on one side (a sliver P), do not filter at all.
    const double sc = n.dot(centroid) - d;
    if (std::abs(sc) <= 2.0 * margin) return false;
    if (sc > 0.0) n = -n, d = -d;
    if (!n.allFinite() || !std::isfinite(d) || !(margin > 1e-280) || !std::isfinite(margin)) return false;
    pl.nx.push_back(n.x()), pl.ny.push_back(n.y()), pl.nz.push_back(n.z()), pl.rhs.push_back(d - margin);
  }
  return true;
}

// The indices of the points not strictly inside every plane, ascending.
std::vector<int> not_strictly_inside(const std::vector<Vec>& points, const InnerPlanes& pl) {
  const std::size_t m = points.size(), F = pl.rhs.size();
  std::vector<int> keep;
  // Blocks of points in SoA form, faces outer: the inner loop vectorises.
  constexpr std::size_t block = 64;
  std::array<double, block> bx, by, bz, worst;
  for (std::size_t i0 = 0; i0 < m; i0 += block) {
    const std::size_t nb = std::min(block, m - i0);
    for (std::size_t j = 0; j < nb; ++j) {
      bx[j] = points[i0 + j].x(), by[j] = points[i0 + j].y(), bz[j] = points[i0 + j].z();
      worst[j] = -std::numeric_limits<double>::infinity();
    }
    for (std::size_t f = 0; f < F; ++f) {
      const double a = pl.nx[f], b = pl.ny[f], c = pl.nz[f], r = pl.rhs[f];
      for (std::size_t j = 0; j < nb; ++j) {
        const double t = a * bx[j] + b * by[j] + c * bz[j] - r;
        worst[j] = t > worst[j] ? t : worst[j];
      }
    }
    for (std::size_t j = 0; j < nb; ++j)
      if (!(worst[j] < 0.0)) keep.push_back(static_cast<int>(i0 + j));
  }
  return keep;
}

// Akl-Toussaint prefilter: Q = the extreme points of the cloud along 24 directions (both signs),
// P = hull(Q) (CGAL, exact). A point strictly inside P is strictly
// inside hull(points), hence no hull vertex and not even on its boundary, so dropping it leaves
// the hull and its vertex set unchanged. "Strictly inside" is decided in double with a margin
// that bounds the rounding error of the plane test (inner_planes), so a point near a face of P is
// kept: keeping extra points is harmless, losing a vertex is not. Returns the kept indices in
// ascending order (duplicates of a point are kept or dropped together: same coordinates, same
// arithmetic), or every index when Q does not span 3-D (P has no interior).
std::vector<int> outside_inner_polytope(const std::vector<Vec>& points) {
  const std::size_t m = points.size();
  std::vector<int> all(m);
  std::iota(all.begin(), all.end(), 0);
  Vec mean = Vec::Zero();
  Vec bmin = points[0], bmax = points[0];
  for (const Vec& p : points) mean += p, bmin = bmin.cwiseMin(p), bmax = bmax.cwiseMax(p);
  if (!bmin.allFinite() || !bmax.allFinite()) return all;
  mean /= static_cast<double>(m);
  const std::vector<int> q = extreme_points(points, mean);
  InnerPlanes pl;
  if (!inner_planes(points, q, bmin, bmax, pl)) return all;
  return not_strictly_inside(points, pl);
}

// Quickhull (Barber, Dobkin, Huhdanpaa 1996) with CGAL's exact orientation predicate, for point
// sets in general position only: the moment any predicate it evaluates is exactly zero (four
// coplanar points), it gives up and returns false, and the caller runs CGAL instead. Without a
// zero, every visibility and outside-set decision is exact, so the vertex set is the hull's,
// the same as CGAL's. pts are distinct.
class Quickhull {
 public:
  explicit Quickhull(const std::vector<Point>& pts) : pts_(pts), n_(static_cast<int>(pts.size())), P_(n_), faces_(buffer()) {
    Vec lo = Vec::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (int i = 0; i < n_; ++i) {
      P_[i] = Vec(pts[i].x(), pts[i].y(), pts[i].z());
      lo = lo.cwiseMin(P_[i]), hi = hi.cwiseMax(P_[i]);
    }
    D_ = (hi - lo).maxCoeff(), X_ = std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff());
    filter_ = D_ > 1e-100 && X_ < 1e100;  // else every test exact
  }

  // The hull's vertex indices into pts (unsorted); false when it gave up.
  bool run(std::vector<int>& vertices) {
    if (!tetrahedron()) return false;
    std::vector<int> stack = {0, 1, 2, 3};
    starts_.assign(n_, -1);
    while (!stack.empty()) {
      const int f0 = stack.back();
      stack.pop_back();
      if (!faces_[f0].alive || faces_[f0].outside.empty()) continue;
      if (!expand(f0, stack)) return false;
    }
    vertices.clear();
    for (const Face& f : faces_)
      if (f.alive) vertices.insert(vertices.end(), f.v.begin(), f.v.end());
    return true;
  }

 private:
  struct Face {
    std::array<int, 3> v;   // counter-clockwise seen from outside
    std::array<int, 3> nb;  // face across edge (v[i], v[i+1])
    std::vector<int> outside;
    Vec normal;             // fl((v1 - v0) x (v2 - v0))
    double offset, margin;  // fl(normal . v0); rounding bound as in inner_planes
    bool alive = true;
  };

  // Reused per thread: a new buffer per call of this size (100 B a face, thousands of faces) came
  // from mmap and cost more in page faults than the hull itself. A huge one is not kept.
  static std::vector<Face>& buffer() {
    thread_local std::vector<Face> faces;
    if (faces.capacity() > (1u << 16)) std::vector<Face>().swap(faces);
    faces.clear();
    return faces;
  }

  void set_plane(Face& f) const {
    const Vec e1 = P_[f.v[1]] - P_[f.v[0]], e2 = P_[f.v[2]] - P_[f.v[0]];
    f.normal = e1.cross(e2);
    f.offset = f.normal.dot(P_[f.v[0]]);
    f.margin =
        1e-13 * (e1.cwiseAbs().maxCoeff() * e2.cwiseAbs().maxCoeff() * D_ + f.normal.cwiseAbs().sum() * X_);
    if (!filter_ || !std::isfinite(f.margin) || !(f.margin > 1e-280))
      f.margin = std::numeric_limits<double>::infinity();
  }

  // Strictly outside f's plane: orientation(v0, v1, v2, q) positive, from the rounded plane when
  // it is clear of the margin, else exactly.
  bool above(const Face& f, int q) {
    const double t = f.normal.dot(P_[q]) - f.offset;
    if (t > f.margin) return true;
    if (t < -f.margin) return false;
    const CGAL::Orientation o = CGAL::orientation(pts_[f.v[0]], pts_[f.v[1]], pts_[f.v[2]], pts_[q]);
    if (o == CGAL::COPLANAR) degenerate_ = true;
    return o == CGAL::POSITIVE;
  }

  // Initial tetrahedron: lowest and highest x, then the first points off their line and plane;
  // every other point in the outside set of the first face it is above.
  bool tetrahedron() {
    const std::vector<Point>& pts = pts_;
    int a = 0, b = 0;
    for (int i = 1; i < n_; ++i) {
      if (pts[i].x() < pts[a].x()) a = i;
      if (pts[i].x() > pts[b].x()) b = i;
    }
    if (a == b) return false;
    int c = -1, d = -1;
    for (int i = 0; i < n_ && c < 0; ++i)
      if (!CGAL::collinear(pts[a], pts[b], pts[i])) c = i;
    if (c < 0) return false;
    for (int i = 0; i < n_ && d < 0; ++i)
      if (CGAL::orientation(pts[a], pts[b], pts[c], pts[i]) != CGAL::COPLANAR) d = i;
    if (d < 0) return false;
    if (CGAL::orientation(pts[a], pts[b], pts[c], pts[d]) == CGAL::POSITIVE) std::swap(b, c);
    // orientation(a, b, c, d) negative: faces abc, adb, bdc, cda face outwards.
    std::vector<Face>& faces = faces_;
    faces.resize(4);
    faces[0].v = {a, b, c}, faces[1].v = {a, d, b}, faces[2].v = {b, d, c}, faces[3].v = {c, d, a};
    for (Face& f : faces) set_plane(f);
    for (int f = 0; f < 4; ++f)
      for (int e = 0; e < 3; ++e) {
        const int u = faces[f].v[e], w = faces[f].v[(e + 1) % 3];
        for (int g = 0; g < 4; ++g)
          for (int h = 0; h < 3; ++h)
            if (faces[g].v[h] == w && faces[g].v[(h + 1) % 3] == u) faces[f].nb[e] = g;
      }
    for (int i = 0; i < n_; ++i) {
      if (i == a || i == b || i == c || i == d) continue;
      for (int f = 0; f < 4; ++f)
        if (above(faces[f], i)) {
          faces[f].outside.push_back(i);
          break;
        }
      if (degenerate_) return false;
    }
    return true;
  }

  // Furthest outside point of face f0 (rounded distances: any strictly outside point would do).
  int furthest(int f0) const {
    const Face& F0 = faces_[f0];
    const K::Vector_3 nrm = CGAL::cross_product(pts_[F0.v[1]] - pts_[F0.v[0]], pts_[F0.v[2]] - pts_[F0.v[0]]);
    int p = F0.outside[0];
    double far = -1.0;
    for (int q : F0.outside) {
      const double t = nrm * (pts_[q] - pts_[F0.v[0]]);
      if (t > far) far = t, p = q;
    }
    return p;
  }

  bool is_visible(int f) const { return seen_[f] == round_; }

  // Visible faces from p: flood from f0 (the visible region is connected); then the horizon,
  // the directed edges (u, w) of visible faces not visible across, and the faces across them.
  bool visible_region(int f0, int p) {
    ++round_;
    seen_.resize(faces_.size(), 0);
    visible_ = {f0};
    seen_[f0] = round_;
    horizon_.clear(), horizon_face_.clear();
    for (std::size_t k = 0; k < visible_.size(); ++k) {
      const int f = visible_[k];
      for (int e = 0; e < 3; ++e) {
        const int g = faces_[f].nb[e];
        if (is_visible(g)) continue;
        if (above(faces_[g], p)) {
          seen_[g] = round_;
          visible_.push_back(g);
        }
        if (degenerate_) return false;
      }
    }
    for (int f : visible_)
      for (int e = 0; e < 3; ++e)
        if (!is_visible(faces_[f].nb[e])) {
          horizon_.push_back({faces_[f].v[e], faces_[f].v[(e + 1) % 3]});
          horizon_face_.push_back(faces_[f].nb[e]);
        }
    return true;
  }

  // One new face (u, w, p) per horizon edge, from index first; in general position the horizon
  // is one simple loop, so each vertex starts exactly one horizon edge.
  bool cone(int p, int first) {
    std::vector<Face>& faces = faces_;
    for (std::size_t h = 0; h < horizon_.size(); ++h) {
      if (starts_[horizon_[h][0]] >= 0) return false;  // not a simple loop: leave it to CGAL
      starts_[horizon_[h][0]] = first + static_cast<int>(h);
    }
    for (std::size_t h = 0; h < horizon_.size(); ++h) {
      const auto [u, w] = horizon_[h];
      Face nf;
      nf.v = {u, w, p};
      set_plane(nf);
      nf.nb[0] = horizon_face_[h];
      nf.nb[1] = starts_[w];  // the new face (w, x, p) shares (p, w)
      if (nf.nb[1] < 0) return false;
      nf.nb[2] = -1;  // (p, u): set below from the face (x, u, p)
      Face& g = faces[horizon_face_[h]];
      for (int e = 0; e < 3; ++e)
        if (g.v[e] == w && g.v[(e + 1) % 3] == u) g.nb[e] = first + static_cast<int>(h);
      faces.push_back(std::move(nf));
    }
    for (std::size_t h = 0; h < horizon_.size(); ++h)
      faces[faces[first + h].nb[1]].nb[2] = first + static_cast<int>(h);
    for (std::size_t h = 0; h < horizon_.size(); ++h) starts_[horizon_[h][0]] = -1;
    return true;
  }

  // Adds face f0's furthest point to the hull; the new faces with outside points onto stack.
  bool expand(int f0, std::vector<int>& stack) {
    const int p = furthest(f0);
    if (!visible_region(f0, p)) return false;
    const int first = static_cast<int>(faces_.size());
    if (!cone(p, first)) return false;
    // The visible faces' outside points go to the first new face they are above, else inside.
    for (int f : visible_) {
      faces_[f].alive = false;
      std::vector<int> pool = std::move(faces_[f].outside);
      for (int q : pool) {
        if (q == p) continue;
        for (std::size_t g = first; g < faces_.size(); ++g)
          if (above(faces_[g], q)) {
            faces_[g].outside.push_back(q);
            break;
          }
        if (degenerate_) return false;
      }
    }
    for (std::size_t g = first; g < faces_.size(); ++g)
      if (!faces_[g].outside.empty()) stack.push_back(static_cast<int>(g));
    return true;
  }

  const std::vector<Point>& pts_;
  const int n_;
  std::vector<Vec> P_;
  std::vector<Face>& faces_;
  double D_ = 0.0, X_ = 0.0;
  bool filter_ = false;
  bool degenerate_ = false;
  std::vector<int> visible_, horizon_face_, starts_;
  std::vector<std::array<int, 2>> horizon_;
  std::vector<int> seen_;  // seen_[f] == round_: f already tested visible in this round
  int round_ = 0;
};

bool general_position_hull(const std::vector<Point>& pts, std::vector<int>& vertices) {
  return Quickhull(pts).run(vertices);
}

}  // namespace

std::vector<int> convex_hull_vertices(const std::vector<Vec>& points) {
  if (points.empty()) throw std::invalid_argument("convex_hull_vertices: empty point set");
  // NaN has no place in a hull (and would break the sorts' ordering).
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!points[i].allFinite())
      throw std::invalid_argument("convex_hull_vertices: point " + std::to_string(i) + " is not finite");
  const std::vector<int> kept = outside_inner_polytope(points);  // ascending
  auto to_points = [&](const std::vector<int>& idx) {
    std::vector<Point> pts;
    pts.reserve(idx.size());
    for (int i : idx) pts.emplace_back(points[i].x(), points[i].y(), points[i].z());
    return pts;
  };
  std::vector<int> out, hv;
  // Common case first, without a dedupe sort: an exact duplicate among the kept points always
  // makes the quickhull meet a zero orientation (the copy of a vertex lies on each face through
  // it), so its success means distinct points, more than four of them.
  if (kept.size() > 4 && general_position_hull(to_points(kept), hv)) {
    for (int i : hv) out.push_back(kept[i]);
  } else {
    // Exact duplicates removed (the lowest index represents them); CGAL's quickhull through
    // the index adapter crashed on such inputs, so it runs on plain unique points here.
    const std::vector<int> u = unique_points(points, kept);
    if (u.size() <= 4) {
      // Four or fewer distinct points: all of them (the prefilter never drops points then: Q
      // would be these points and P has no interior point of the set).
      out = u;
    } else {
      const std::vector<Point> pts = to_points(u);
      if (u.size() < kept.size() && general_position_hull(pts, hv)) {
        for (int i : hv) out.push_back(u[i]);
      } else {
        std::vector<Point> ext;
        CGAL::extreme_points_3(pts, std::back_inserter(ext));
        // u is sorted by coordinates: map each extreme point back by binary search.
        for (const Point& e : ext) {
          const Vec p(e.x(), e.y(), e.z());
          const auto it = std::lower_bound(u.begin(), u.end(), p,
                                           [&](int a, const Vec& b) { return less_xyz(points[a], b); });
          if (it != u.end() && same_xyz(points[*it], p)) out.push_back(*it);
        }
      }
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace fg

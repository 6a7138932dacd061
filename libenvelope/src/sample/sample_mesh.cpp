#include "envelope/sample/sample_mesh.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "geometry/random_stream.hpp"
#include "formats/io.hpp"
#include "formats/ply_metadata.hpp"

namespace fg {

double triangle_cover_radius(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                             const Eigen::Vector3d& c) {
  const double la2 = (b - c).squaredNorm(), lb2 = (c - a).squaredNorm(), lc2 = (a - b).squaredNorm();
  const double l2max = std::max({la2, lb2, lc2});
  // Right or obtuse: the smallest enclosing circle has the longest edge as diameter.
  if (2.0 * l2max >= la2 + lb2 + lc2) return 0.5 * std::sqrt(l2max);
  const double twice_area = (b - a).cross(c - a).norm();
  return std::sqrt(la2) * std::sqrt(lb2) * std::sqrt(lc2) / (2.0 * twice_area);
}

namespace {

// Corners and face normal of one triangle side by side: a random pick touches one record
// instead of an index triple, three vertices and a normal spread over memory.
struct TriangleRecord {
  Eigen::Vector3d a, b, c, normal;
};

// Per-triangle data every mode needs.
struct Prepared {
  const TriangleMesh* mesh = nullptr;
  std::vector<Eigen::Vector3d> face_normal;
  std::vector<Eigen::Vector3d> vertex_normal;  // only with smooth_normals
  std::vector<double> cumulative_area;         // inclusive prefix sums
  double total_area = 0.0;
  // Random modes: guide[g] = upper_bound(cumulative_area, g * total_area / G), G = guide.size() - 1,
  // so the triangle of x lies between guide[g - 1] and guide[g + 2] for g = floor(x / step)
  // even when that floor is off by one from rounding (same answer as a full binary search).
  std::vector<std::uint32_t> guide;
  std::vector<TriangleRecord> records;
};

Prepared prepare(const TriangleMesh& mesh, bool smooth, bool random) {
  Prepared p;
  p.mesh = &mesh;
  const std::size_t nt = mesh.num_triangles();
  p.face_normal.resize(nt);
  p.cumulative_area.resize(nt);
  double acc = 0.0;
  for (std::size_t t = 0; t < nt; ++t) {
    p.face_normal[t] = mesh.normal(t);
    // Degenerate triangles get no area, so uniform picking never lands on them.
    if (p.face_normal[t].squaredNorm() > 0.0) acc += mesh.area(t);
    p.cumulative_area[t] = acc;
  }
  p.total_area = acc;
  if (random) {
    const std::size_t g = std::max<std::size_t>(1, nt);
    p.guide.resize(g + 1);
    const double step = acc / static_cast<double>(g);
    for (std::size_t j = 0; j <= g; ++j)
      p.guide[j] = static_cast<std::uint32_t>(
          std::upper_bound(p.cumulative_area.begin(), p.cumulative_area.end(), static_cast<double>(j) * step) -
          p.cumulative_area.begin());
    p.records.resize(nt);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nt, 4096), [&](const auto& r) {
      for (std::size_t t = r.begin(); t != r.end(); ++t) {
        const Eigen::Vector3i& f = mesh.triangles[t];
        p.records[t] = {mesh.vertices[f[0]], mesh.vertices[f[1]], mesh.vertices[f[2]], p.face_normal[t]};
      }
    });
  }
  if (smooth) {
    p.vertex_normal.assign(mesh.num_vertices(), Eigen::Vector3d::Zero());
    for (std::size_t t = 0; t < nt; ++t) {
      const Eigen::Vector3i& f = mesh.triangles[t];
      // Unnormalised cross product: area weighting.
      const Eigen::Vector3d w = (mesh.vertices[f[1]] - mesh.vertices[f[0]])
                                    .cross(mesh.vertices[f[2]] - mesh.vertices[f[0]]);
      for (int k = 0; k < 3; ++k) p.vertex_normal[f[k]] += w;
    }
    for (auto& n : p.vertex_normal) {
      const double l = n.norm();
      if (l > 0.0) n /= l;
    }
  }
  return p;
}

// The triangle of x in [0, total_area]: upper_bound on the cumulative area, narrowed by the
// guide table (same answer as a search over the whole array).
std::size_t pick_triangle(const Prepared& p, double x) {
  const std::size_t g = p.guide.size() - 1;
  const auto b = std::min<std::size_t>(g - 1, static_cast<std::size_t>(x / p.total_area * static_cast<double>(g)));
  const auto first = p.cumulative_area.begin() + p.guide[b > 0 ? b - 1 : 0];
  const auto last = p.cumulative_area.begin() + p.guide[std::min(g, b + 2)];
  auto it = std::upper_bound(first, last, x);
  if (it == p.cumulative_area.end()) --it;  // x rounded up to total
  return static_cast<std::size_t>(it - p.cumulative_area.begin());
}

// The point of triangle t with warped barycentrics (r1 = sqrt(u1), u2): uniform on the triangle.
void place(const Prepared& p, std::size_t t, double r1, double u2, Eigen::Vector3d& pos, Eigen::Vector3d& nrm) {
  const double w1 = r1 * (1.0 - u2), w2 = r1 * u2, w0 = 1.0 - w1 - w2;
  const TriangleRecord& tr = p.records[t];
  pos = w0 * tr.a + w1 * tr.b + w2 * tr.c;
  nrm = tr.normal;
  if (!p.vertex_normal.empty()) {
    const Eigen::Vector3i& f = p.mesh->triangles[t];
    const Eigen::Vector3d s =
        w0 * p.vertex_normal[f[0]] + w1 * p.vertex_normal[f[1]] + w2 * p.vertex_normal[f[2]];
    const double l = s.norm();
    if (l > 1e-12) nrm = s / l;
  }
}

// One area-weighted uniform point: triangle by the cumulative area, then the square-root
// barycentric warp. Draws three numbers from rng, in this order: area, warp, split.
void random_point(const Prepared& p, RandomStream& rng, Eigen::Vector3d& pos, Eigen::Vector3d& nrm) {
  const std::size_t t = pick_triangle(p, rng.uniform() * p.total_area);
  const double r1 = std::sqrt(rng.uniform());
  const double u2 = rng.uniform();
  place(p, t, r1, u2, pos, nrm);
}

// random_point for points [begin, end) of one stream, in batches: all random numbers of a batch
// first (same order as random_point), then the triangle searches with the records prefetched,
// then the points, so the cache misses of a batch overlap. Same output as the plain loop.
void random_points(const Prepared& p, RandomStream& rng, std::size_t begin, std::size_t end, PointCloud& cloud) {
  constexpr std::size_t kBatch = 32;
  double x[kBatch], r1[kBatch], u2[kBatch];
  std::size_t tri[kBatch];
  for (std::size_t i = begin; i < end; i += kBatch) {
    const std::size_t m = std::min(kBatch, end - i);
    for (std::size_t j = 0; j < m; ++j) {
      x[j] = rng.uniform() * p.total_area;
      r1[j] = std::sqrt(rng.uniform());
      u2[j] = rng.uniform();
    }
    for (std::size_t j = 0; j < m; ++j) {
      tri[j] = pick_triangle(p, x[j]);
      __builtin_prefetch(&p.records[tri[j]]);
      __builtin_prefetch(reinterpret_cast<const char*>(&p.records[tri[j]]) + 64);
    }
    for (std::size_t j = 0; j < m; ++j) place(p, tri[j], r1[j], u2[j], cloud.points[i + j], cloud.normals[i + j]);
  }
}

constexpr std::size_t kChunk = 1 << 16;

void sample_uniform(const Prepared& p, const SampleOptions& opt, PointCloud& cloud) {
  const std::size_t n = opt.points;
  cloud.points.resize(n);
  cloud.normals.resize(n);
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  const std::size_t group = 16;  // chunks per progress report
  for (std::size_t g0 = 0; g0 < chunks; g0 += group) {
    const std::size_t g1 = std::min(chunks, g0 + group);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(g0, g1), [&](const auto& r) {
      for (std::size_t c = r.begin(); c != r.end(); ++c) {
        RandomStream rng(opt.seed, c);
        random_points(p, rng, c * kChunk, std::min(n, (c + 1) * kChunk), cloud);
      }
    });
    if (opt.progress) opt.progress(static_cast<double>(g1) / static_cast<double>(chunks));
  }
}

// Integer cell of a point; neighbours are found by offsetting these integers (offsetting the
// position instead can skip a cell when the point is within rounding of a cell boundary).
Eigen::Vector3<std::int64_t> cell_of(const Eigen::Vector3d& q, double cell) {
  return {static_cast<std::int64_t>(std::floor(q.x() / cell)), static_cast<std::int64_t>(std::floor(q.y() / cell)),
          static_cast<std::int64_t>(std::floor(q.z() / cell))};
}

std::uint64_t cell_key(const Eigen::Vector3<std::int64_t>& c) {
  // 21 bits per axis; wrap-around only merges far cells, which costs a test, never a miss.
  auto b = [](std::int64_t x) { return static_cast<std::uint64_t>(x) & 0x1FFFFF; };
  return (b(c.x()) << 42) | (b(c.y()) << 21) | b(c.z());
}

void sample_blue_noise(const Prepared& p, const SampleOptions& opt, PointCloud& cloud) {
  const double h = opt.spacing;
  const double darts = std::ceil(opt.darts_per_area * p.total_area / (h * h));
  if (!(darts <= kMaxBlueNoiseDarts))
    throw std::invalid_argument("sample_mesh: spacing " + format_double(h) +
                                " is too small for this mesh (would throw " +
                                format_double(darts) + " darts, limit " + format_double(kMaxBlueNoiseDarts) + ")");
  const auto total = static_cast<std::size_t>(std::max(1.0, darts));
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid;  // lookups only
  RandomStream rng(opt.seed, 0);
  const double h2 = h * h;
  Eigen::Vector3d pos, nrm;
  for (std::size_t d = 0; d < total; ++d) {
    random_point(p, rng, pos, nrm);
    bool ok = true;
    const Eigen::Vector3<std::int64_t> base = cell_of(pos, h);
    for (int dx = -1; dx <= 1 && ok; ++dx)
      for (int dy = -1; dy <= 1 && ok; ++dy)
        for (int dz = -1; dz <= 1 && ok; ++dz) {
          const auto it = grid.find(cell_key(base + Eigen::Vector3<std::int64_t>(dx, dy, dz)));
          if (it == grid.end()) continue;
          for (std::uint32_t j : it->second)
            if ((cloud.points[j] - pos).squaredNorm() < h2) {
              ok = false;
              break;
            }
        }
    if (ok) {
      grid[cell_key(base)].push_back(static_cast<std::uint32_t>(cloud.points.size()));
      cloud.points.push_back(pos);
      cloud.normals.push_back(nrm);
    }
    if (opt.progress && (d & 0xFFFFF) == 0) opt.progress(static_cast<double>(d) / total);
  }
}

// Bit pattern of a double, with -0 and +0 kept apart (bit-identical means bit-identical).
std::uint64_t bits(double x) {
  std::uint64_t u;
  std::memcpy(&u, &x, sizeof u);
  return u;
}

void sample_cover(const Prepared& p, double h, PointCloud& cloud, double& radius,
                  const SampleOptions& opt) {
  const TriangleMesh& mesh = *p.mesh;
  const std::size_t nt = mesh.num_triangles();
  std::vector<std::uint32_t> m(nt, 0);
  std::vector<std::size_t> offset(nt + 1, 0);
  double r = 0.0, extent = 0.0;
  for (std::size_t t = 0; t < nt; ++t) {
    if (p.face_normal[t].squaredNorm() == 0.0) {
      offset[t + 1] = offset[t];
      continue;
    }
    const Eigen::Vector3i& f = mesh.triangles[t];
    const Eigen::Vector3d &a = mesh.vertices[f[0]], &b = mesh.vertices[f[1]], &c = mesh.vertices[f[2]];
    const double longest = std::sqrt(std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()}));
    const double mt = std::max(1.0, std::ceil(longest / h));
    if (mt > 1e5) throw std::invalid_argument("sample_mesh: cover spacing " + format_double(h) +
                                              " is too small for triangle " + std::to_string(t));
    m[t] = static_cast<std::uint32_t>(mt);
    r = std::max(r, triangle_cover_radius(a, b, c) / mt);
    extent = std::max({extent, a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff(), c.cwiseAbs().maxCoeff()});
    const std::size_t k = m[t] + 1;
    offset[t + 1] = offset[t] + k * (k + 1) / 2;
  }
  if (offset[nt] > 400'000'000)
    throw std::invalid_argument("sample_mesh: cover spacing " + format_double(h) +
                                " gives " + std::to_string(offset[nt]) + " points (limit 4e8)");
  // Sample positions are rounded to double: allow for a few ulps of the coordinates.
  radius = r * (1.0 + 1e-12) + 16.0 * std::numeric_limits<double>::epsilon() * extent;
  std::vector<Eigen::Vector3d> pts(offset[nt]);
  std::vector<std::uint32_t> owner(offset[nt]);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nt, 256), [&](const auto& rg) {
    for (std::size_t t = rg.begin(); t != rg.end(); ++t) {
      if (m[t] == 0) continue;
      const Eigen::Vector3i& f = mesh.triangles[t];
      const Eigen::Vector3d &a = mesh.vertices[f[0]], &b = mesh.vertices[f[1]], &c = mesh.vertices[f[2]];
      const std::uint32_t mt = m[t];
      const double md = mt;
      std::size_t o = offset[t];
      for (std::uint32_t i = 0; i <= mt; ++i)
        for (std::uint32_t j = 0; i + j <= mt; ++j, ++o) {
          owner[o] = static_cast<std::uint32_t>(t);
          if (i == 0 && j == 0) pts[o] = a;  // corners exactly
          else if (i == mt) pts[o] = b;
          else if (j == mt) pts[o] = c;
          else {
            const double w1 = i / md, w2 = j / md, w0 = (mt - i - j) / md;
            pts[o] = w0 * a + w1 * b + w2 * c;
          }
        }
    }
  });
  if (opt.progress) opt.progress(0.5);
  // Drop later copies with bit-identical position and normal; keep generation order.
  std::vector<std::uint32_t> order(pts.size());
  std::iota(order.begin(), order.end(), 0u);
  auto key = [&](std::uint32_t i, int k) {
    return k < 3 ? bits(pts[i][k]) : bits(p.face_normal[owner[i]][k - 3]);
  };
  std::sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) {
    for (int k = 0; k < 6; ++k) {
      const std::uint64_t a = key(x, k), b = key(y, k);
      if (a != b) return a < b;
    }
    return x < y;
  });
  std::vector<char> drop(pts.size(), 0);
  for (std::size_t i = 1; i < order.size(); ++i) {
    bool same = true;
    for (int k = 0; k < 6 && same; ++k) same = key(order[i], k) == key(order[i - 1], k);
    if (same) drop[order[i]] = 1;
  }
  cloud.points.reserve(pts.size());
  cloud.normals.reserve(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (!drop[i]) {
      cloud.points.push_back(pts[i]);
      cloud.normals.push_back(p.face_normal[owner[i]]);
    }
  if (opt.progress) opt.progress(1.0);
}

}  // namespace

SampleResult sample_mesh(const TriangleMesh& input, const SampleOptions& opt) {
  if (input.triangles.empty()) throw std::invalid_argument("sample_mesh: mesh has no triangles");
  if (opt.mode == SampleMode::uniform && opt.points == 0)
    throw std::invalid_argument("sample_mesh: points must be positive");
  if (opt.mode == SampleMode::blue_noise && !(std::isfinite(opt.spacing) && opt.spacing > 0.0))
    throw std::invalid_argument("sample_mesh: spacing must be a positive number, got " +
                                format_double(opt.spacing));
  if (opt.mode == SampleMode::cover && !(std::isfinite(opt.cover_spacing) && opt.cover_spacing >= 0.0))
    throw std::invalid_argument("sample_mesh: cover spacing must be >= 0, got " +
                                format_double(opt.cover_spacing));
  if (opt.mode == SampleMode::cover && opt.smooth_normals)
    throw std::invalid_argument(
        "sample_mesh: smooth normals need the uniform or blue-noise mode (cover mode uses face normals)");
  SampleResult res;
  res.topology = mesh_topology(input);
  TriangleMesh oriented;
  const TriangleMesh* mesh = &input;
  // One closed, consistently wound shell of positive volume is already outward: orient_outward
  // would flip nothing, so skip it and the copy.
  const bool already_outward = res.topology.oriented() && res.topology.components == 1 && signed_volume(input) > 0.0;
  if (opt.orient && !already_outward) {
    oriented = input;
    res.triangles_flipped = orient_outward(oriented);
    mesh = &oriented;
  }
  const Prepared p = prepare(*mesh, opt.smooth_normals, opt.mode != SampleMode::cover);
  if (!(p.total_area > 0.0)) throw std::invalid_argument("sample_mesh: mesh has zero area");
  PointCloud& cloud = res.cloud;
  switch (opt.mode) {
    case SampleMode::uniform:
      sample_uniform(p, opt, cloud);
      append_metadata(cloud.comments, {.sampler = "uniform", .sampler_seed = opt.seed, .points = opt.points});
      break;
    case SampleMode::blue_noise:
      sample_blue_noise(p, opt, cloud);
      append_metadata(cloud.comments, {.sampler = "blue-noise", .sampler_seed = opt.seed, .spacing = opt.spacing});
      break;
    case SampleMode::cover: {
      const double h = opt.cover_spacing > 0.0 ? opt.cover_spacing : std::sqrt(p.total_area / 20000.0);
      res.cover_spacing = h;
      sample_cover(p, h, cloud, res.cover_radius, opt);
      append_metadata(cloud.comments, {.sampler = "cover", .sampler_seed = opt.seed, .cover_spacing = h,
                                       .cover_radius = res.cover_radius});
      break;
    }
  }
  append_metadata(cloud.comments, {.smooth_normals = opt.smooth_normals});
  return res;
}

}  // namespace fg

#include "envelope/core/blade_scene.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "formats/io.hpp"

namespace fg {

std::vector<Eigen::Vector2d> naca4_section(double m, double p, double t, int n) {
  if (n < 4) throw std::invalid_argument("naca4_section: chord_points must be >= 4, got " + std::to_string(n));
  if (!(t > 0.0 && t <= 0.4)) throw std::invalid_argument("naca4_section: thickness must be in (0, 0.4], got " + format_double(t));
  if (!(m >= 0.0 && m < 0.1)) throw std::invalid_argument("naca4_section: camber must be in [0, 0.1), got " + format_double(m));
  if (m > 0.0 && !(p > 0.0 && p < 1.0))
    throw std::invalid_argument("naca4_section: camber position must be in (0, 1), got " + format_double(p));
  std::vector<Eigen::Vector2d> upper(n + 1), lower(n + 1);
  for (int i = 0; i <= n; ++i) {
    const double x = 0.5 * (1.0 - std::cos(std::numbers::pi * i / n));  // cosine spacing
    // Half thickness, closed trailing edge variant (-0.1036): yt(1) = 0.
    const double yt = 5.0 * t * (0.2969 * std::sqrt(x) - 0.1260 * x - 0.3516 * x * x +
                                 0.2843 * x * x * x - 0.1036 * x * x * x * x);
    double yc = 0.0, dyc = 0.0;
    if (m > 0.0) {
      if (x < p) {
        yc = m / (p * p) * (2.0 * p * x - x * x);
        dyc = 2.0 * m / (p * p) * (p - x);
      } else {
        yc = m / ((1 - p) * (1 - p)) * ((1.0 - 2.0 * p) + 2.0 * p * x - x * x);
        dyc = 2.0 * m / ((1 - p) * (1 - p)) * (p - x);
      }
    }
    const double th = std::atan(dyc);
    upper[i] = {x - yt * std::sin(th), yc + yt * std::cos(th)};
    lower[i] = {x + yt * std::sin(th), yc - yt * std::cos(th)};
  }
  upper[0] = lower[0] = {0.0, 0.0};
  upper[n] = lower[n] = {1.0, 0.0};
  // Counter-clockwise seen from +z: trailing edge, upper side to the leading edge, lower back.
  std::vector<Eigen::Vector2d> ring;
  ring.reserve(2 * n);
  for (int r = 0; r < n; ++r) ring.push_back(upper[n - r]);
  for (int i = 0; i < n; ++i) ring.push_back(lower[i]);
  return ring;
}

namespace {

void check(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("make_blade_scene: " + what);
}

// Ring index of the upper/lower point at chord station i (0 = leading edge, n = trailing edge).
int upper_index(int i, int n) { return i == n ? 0 : n - i; }
int lower_index(int i, int n) { return i == n ? 0 : n + i; }

void add_blade(const BladeOptions& b, double y_offset, TriangleMesh& mesh) {
  const int n = b.chord_points, ns = b.span_stations;
  const std::vector<Eigen::Vector2d> ring = naca4_section(b.camber, b.camber_pos, b.thickness, n);
  const int rn = static_cast<int>(ring.size());  // 2n
  const int base = static_cast<int>(mesh.vertices.size());
  const double chord_tip = b.chord_tip > 0.0 ? b.chord_tip : b.chord;
  for (int k = 0; k <= ns; ++k) {
    const double s = static_cast<double>(k) / ns;
    const double z = b.span * s;
    const double c = b.chord + (chord_tip - b.chord) * s;
    const double tw = b.twist_hub + (b.twist_tip - b.twist_hub) * s;
    const double ct = std::cos(tw), st = std::sin(tw);
    const double dx = z * std::tan(b.sweep), dy = z * std::tan(b.lean) + y_offset;
    for (const auto& q : ring) {
      const double x = (q.x() - b.stack) * c, y = q.y() * c;
      mesh.vertices.emplace_back(ct * x - st * y + dx, st * x + ct * y + dy, z);
    }
  }
  auto v = [&](int k, int r) { return base + k * rn + (r % rn); };
  for (int k = 0; k < ns; ++k)
    for (int r = 0; r < rn; ++r) {
      // Ring is counter-clockwise about +z: (A, B, C) with B after A and C above B faces out.
      mesh.triangles.emplace_back(v(k, r), v(k, r + 1), v(k + 1, r + 1));
      mesh.triangles.emplace_back(v(k, r), v(k + 1, r + 1), v(k + 1, r));
    }
  // Caps: strips between upper and lower points of the same chord station.
  for (int i = 0; i < n; ++i) {
    const int l0 = lower_index(i, n), l1 = lower_index(i + 1, n);
    const int u0 = upper_index(i, n), u1 = upper_index(i + 1, n);
    // Tip (outward +z): counter-clockwise l0, l1, u1, u0.
    if (l1 != u1) mesh.triangles.emplace_back(v(ns, l0), v(ns, l1), v(ns, u1));
    if (l0 != u0) mesh.triangles.emplace_back(v(ns, l0), v(ns, u1), v(ns, u0));
    // Hub (outward -z): reversed.
    if (l1 != u1) mesh.triangles.emplace_back(v(0, l0), v(0, u1), v(0, l1));
    if (l0 != u0) mesh.triangles.emplace_back(v(0, l0), v(0, u0), v(0, u1));
  }
}

}  // namespace

TriangleMesh make_blade_scene(const BladeSceneOptions& opt) {
  const BladeOptions& b = opt.blade;
  check(std::isfinite(b.chord) && b.chord > 0.0, "chord must be positive, got " + format_double(b.chord));
  check(std::isfinite(b.chord_tip) && b.chord_tip >= 0.0, "chord_tip must be positive (or 0 for no taper)");
  check(std::isfinite(b.span) && b.span > 0.0, "span must be positive, got " + format_double(b.span));
  check(b.span_stations >= 1 && b.span_stations <= 100000, "span_stations must be in [1, 100000]");
  check(b.chord_points >= 4 && b.chord_points <= 100000, "chord_points must be in [4, 100000]");
  for (double a : {b.twist_hub, b.twist_tip, b.lean, b.sweep, b.stack}) check(std::isfinite(a), "non-finite angle or stack");
  check(std::abs(b.lean) < 1.4 && std::abs(b.sweep) < 1.4, "lean and sweep must be below 80 degrees");
  check(opt.count >= 1 && opt.count <= 1000, "count must be in [1, 1000], got " + std::to_string(opt.count));
  check(opt.position.allFinite() && opt.rpy.allFinite(), "non-finite position or orientation");
  // Work and size bounded before anything is built (formats/README.md "Meshes": |c| <= 1e6 m).
  const double triangles = 4.0 * opt.count * b.chord_points * (b.span_stations + 1.0);
  check(triangles <= static_cast<double>(kMaxSceneTriangles),
        "about " + format_double(triangles) + " triangles (count x 4 x chord_points x (span_stations + 1)), more than the limit of " +
            std::to_string(kMaxSceneTriangles));
  check(b.chord <= kMaxSceneSize && b.chord_tip <= kMaxSceneSize && b.span <= kMaxSceneSize,
        "chord, chord_tip and span must be at most " + format_double(kMaxSceneSize) + " m");
  check(std::isfinite(opt.pitch) && std::abs(opt.pitch) <= kMaxSceneSize && opt.position.cwiseAbs().maxCoeff() <= kMaxSceneSize,
        "pitch and position must be finite and at most " + format_double(kMaxSceneSize) + " m");
  for (double g : opt.gaps) check(std::isfinite(g) && std::abs(g) <= kMaxSceneSize, "gaps must be at most " + format_double(kMaxSceneSize) + " m");
  std::vector<double> pitches = opt.gaps;
  if (pitches.empty()) pitches.assign(static_cast<std::size_t>(opt.count - 1), opt.pitch);
  check(pitches.size() == static_cast<std::size_t>(opt.count - 1),
        "gaps: expected " + std::to_string(opt.count - 1) + " values for " + std::to_string(opt.count) +
            " blades, got " + std::to_string(pitches.size()));

  TriangleMesh one;
  add_blade(b, 0.0, one);
  double ymin = 1e300, ymax = -1e300;
  for (const auto& p : one.vertices) {
    ymin = std::min(ymin, p.y() - p.z() * std::tan(b.lean));
    ymax = std::max(ymax, p.y() - p.z() * std::tan(b.lean));
  }
  TriangleMesh scene;
  double y = 0.0;
  for (int i = 0; i < opt.count; ++i) {
    if (i > 0) {
      const double g = pitches[i - 1];
      check(std::isfinite(g) && g > ymax - ymin,
            "pitch " + format_double(g) + " between blades " + std::to_string(i - 1) + " and " +
                std::to_string(i) + " does not clear the section (extent " + format_double(ymax - ymin) + " m)");
      y += g;
    }
    add_blade(b, y, scene);
  }
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(opt.rpy.z(), Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(opt.rpy.y(), Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(opt.rpy.x(), Eigen::Vector3d::UnitX())).toRotationMatrix();
  for (auto& p : scene.vertices) p = opt.position + R * p;
  return scene;
}

}  // namespace fg

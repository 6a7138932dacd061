#include "geometry/tessellate.hpp"

#include <cmath>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>

namespace fg {
namespace {

struct Sphere {
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> f;
};

Sphere icosphere(int level) {
  Sphere s;
  const double p = (1.0 + std::sqrt(5.0)) / 2.0;
  const double raw[12][3] = {{-1, p, 0}, {1, p, 0}, {-1, -p, 0}, {1, -p, 0}, {0, -1, p}, {0, 1, p},
                             {0, -1, -p}, {0, 1, -p}, {p, 0, -1}, {p, 0, 1}, {-p, 0, -1}, {-p, 0, 1}};
  for (const auto& r : raw) s.v.push_back(Eigen::Vector3d(r[0], r[1], r[2]).normalized());
  const int faces[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                            {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                            {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                            {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (const auto& t : faces) s.f.emplace_back(t[0], t[1], t[2]);
  for (int l = 0; l < level; ++l) {
    std::map<std::uint64_t, int> mid;  // ordered: deterministic vertex numbering
    auto midpoint = [&](int a, int b) {
      const std::uint64_t key = (std::uint64_t(std::min(a, b)) << 32) | std::uint64_t(std::max(a, b));
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      s.v.push_back((s.v[a] + s.v[b]).normalized());
      const int id = int(s.v.size()) - 1;
      mid.emplace(key, id);
      return id;
    };
    std::vector<Eigen::Vector3i> next;
    next.reserve(s.f.size() * 4);
    for (const auto& t : s.f) {
      const int a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), c = midpoint(t[2], t[0]);
      next.emplace_back(t[0], a, c);
      next.emplace_back(t[1], b, a);
      next.emplace_back(t[2], c, b);
      next.emplace_back(a, b, c);
    }
    s.f.swap(next);
  }
  return s;
}

void append(TriangleMesh& out, const SuperEllipsoid& s, const Sphere& sph) {
  const int base = int(out.vertices.size());
  const double two_n = 2.0 * s.exponent;
  for (const auto& unit : sph.v) {
    // Scale the sphere first (exact for n = 1, even triangles for flat bodies), then map
    // radially onto the level-1 surface of eq. 8.
    const Eigen::Vector3d v = unit.cwiseProduct(s.semi_axes);
    double l = 0.0;
    for (int i = 0; i < 3; ++i) l += std::pow(std::abs(v[i] / s.semi_axes[i]), two_n);
    const Eigen::Vector3d x = v / std::pow(l, 1.0 / two_n);
    out.vertices.push_back(s.center + s.rotation * x);
  }
  for (const auto& t : sph.f) out.triangles.emplace_back(t + Eigen::Vector3i::Constant(base));
}

double signed_pow(double t, double e) { return (t < 0 ? -1.0 : 1.0) * std::pow(std::abs(t), e); }

void check_level(int level) {
  if (level < 0 || level > 8)
    throw std::invalid_argument("tessellate: level must be in 0..8, got " + std::to_string(level));
}

}  // namespace

TriangleMesh tessellate(const SuperEllipsoid& s, int level) {
  check_level(level);
  TriangleMesh m;
  append(m, s, icosphere(level));
  return m;
}

TriangleMesh tessellate(const std::vector<SuperEllipsoid>& envelope, int level) {
  check_level(level);
  const Sphere sph = icosphere(level);
  TriangleMesh m;
  for (const auto& s : envelope) append(m, s, sph);
  return m;
}

std::vector<Eigen::Vector3d> surface_grid(const SuperEllipsoid& se, int n_eta, int n_omega) {
  if (n_eta < 2 || n_omega < 1)
    throw std::invalid_argument("surface_grid: need n_eta >= 2 and n_omega >= 1, got " + std::to_string(n_eta) +
                                " x " + std::to_string(n_omega));
  std::vector<Eigen::Vector3d> out;
  out.reserve(static_cast<std::size_t>(n_eta) * n_omega);
  const double e =
      1.0 / se.exponent;  // eq. 7 with powers 2n: x = a f(cos eta) f(cos omega), f = sign |.|^(1/n)
  const double pi = 3.14159265358979323846;
  for (int i = 0; i < n_eta; ++i) {
    const double eta = -0.5 * pi + pi * i / (n_eta - 1);
    for (int j = 0; j < n_omega; ++j) {
      const double om = -pi + 2.0 * pi * j / n_omega;
      const double ce = signed_pow(std::cos(eta), e), sn = signed_pow(std::sin(eta), e);
      const Eigen::Vector3d q(se.semi_axes[0] * ce * signed_pow(std::cos(om), e),
                              se.semi_axes[1] * ce * signed_pow(std::sin(om), e), se.semi_axes[2] * sn);
      out.push_back(se.center + se.rotation * q);
    }
  }
  return out;
}

}  // namespace fg

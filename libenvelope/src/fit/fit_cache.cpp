#include "envelope/fit/fit_cache.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "formats/io.hpp"

namespace fg {

namespace {

// Bump when fit_superellipsoid's results change, so that shapes from another build of the fit
// are not taken (the tools of one build always agree).
constexpr const char* kFitVersion = "fghocbf-fit-cache 2";

struct Fnv {
  std::uint64_t h = 1469598103934665603ULL;
  void bytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 1099511628211ULL;
  }
  void num(double x) { bytes(&x, sizeof x); }
  void vec(const Eigen::Vector3d& v) { num(v.x()), num(v.y()), num(v.z()); }
  void set(const std::vector<Eigen::Vector3d>& P) {
    const std::uint64_t n = P.size();
    bytes(&n, sizeof n);
    for (const auto& p : P) vec(p);
  }
};

// A checksum of the line's digest and its 16 shape numbers (as doubles): a shape edited or
// damaged in transit no longer matches it, and the line is skipped (refitted) instead of a
// different shape being taken because it happens to enclose the set.
std::uint64_t shape_checksum(std::uint64_t digest, const SuperEllipsoid& e) {
  Fnv f;
  f.bytes(&digest, sizeof digest);
  f.vec(e.center);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) f.num(e.rotation(i, j));
  f.vec(e.semi_axes);
  f.num(e.exponent);
  return f.h;
}

std::string hex16(std::uint64_t x) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(x));
  return hex;
}

bool parse_hex16(const std::string& s, std::uint64_t& out) {
  if (s.size() != 16) return false;
  char* end = nullptr;
  out = std::strtoull(s.c_str(), &end, 16);
  return *end == '\0' && s.find_first_not_of("0123456789abcdef") == std::string::npos;
}

}  // namespace

std::uint64_t cluster_digest(const std::vector<Eigen::Vector3d>& samples, const Eigen::Vector3d& normal,
                             const std::vector<Eigen::Vector3d>& enclose, const FitOptions& opt) {
  Fnv f;
  f.bytes(kFitVersion, std::strlen(kFitVersion));
  f.set(samples);
  f.vec(normal);
  f.set(enclose);
  const int method = static_cast<int>(opt.method);
  f.bytes(&method, sizeof method);
  for (double x : {opt.thickness, opt.c_scale, opt.rho, opt.paper_exponent, opt.max_exponent,
                   opt.min_semi_axis, opt.level_margin, opt.step_tolerance})
    f.num(x);
  f.bytes(&opt.evaluations, sizeof opt.evaluations);
  if (opt.exact_axes) f.bytes("exact_axes", 10);  // (absent when off: the digests stay as they were)
  return f.h;
}

std::string known_fit_comment(const KnownFit& k) {
  std::string s = "fghocbf fit " + hex16(k.digest);
  const SuperEllipsoid& e = k.shape;
  for (int j = 0; j < 3; ++j) s += " " + format_double(e.center[j]);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s += " " + format_double(e.rotation(i, j));
  for (int j = 0; j < 3; ++j) s += " " + format_double(e.semi_axes[j]);
  return s + " " + format_double(e.exponent) + " " + hex16(shape_checksum(k.digest, e));
}

std::vector<KnownFit> read_known_fits(const std::vector<std::string>& comments) {
  std::vector<KnownFit> out;
  for (const auto& line : comments) {
    std::istringstream in(line);
    std::string a, b, hex;
    if (!(in >> a >> b >> hex) || a != "fghocbf" || b != "fit") continue;
    KnownFit k;
    if (!parse_hex16(hex, k.digest)) continue;
    char* end = nullptr;
    double v[16];
    std::string w;
    int got = 0;
    for (; got < 16 && in >> w; ++got) {
      v[got] = std::strtod(w.c_str(), &end);
      if (*end != '\0' || w.empty()) break;
    }
    std::string sum_hex;
    std::uint64_t sum = 0;
    if (got != 16 || !(in >> sum_hex) || !parse_hex16(sum_hex, sum) || (in >> w)) continue;
    k.shape.center = Eigen::Vector3d(v[0], v[1], v[2]);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) k.shape.rotation(i, j) = v[3 + 3 * i + j];
    k.shape.semi_axes = Eigen::Vector3d(v[12], v[13], v[14]);
    k.shape.exponent = v[15];
    if (!k.shape.center.allFinite() || !k.shape.rotation.allFinite() ||
        !(k.shape.semi_axes.minCoeff() > 0.0) || !(k.shape.exponent >= 1.0))
      continue;
    if (shape_checksum(k.digest, k.shape) != sum) continue;  // edited or damaged: refit instead
    out.push_back(k);
  }
  return out;
}

}  // namespace fg

#include "envelope/fit/fit_proxy.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>
#include <string>

#include "envelope/fit/convex_hull.hpp"
#include "envelope/fit/min_volume_axes.hpp"
#include "fit_common.hpp"
#include "geometry/whole_power.hpp"

namespace fg {
namespace {

using Vec = Eigen::Vector3d;
using Mat = Eigen::Matrix3d;

using detail::paper_pose;
using detail::PaperPose;

struct ClusterFit {
  SuperEllipsoid shape;
  double worst = std::numeric_limits<double>::infinity();
  int solves = 0;
  bool ok = false;
};

// max_level(se, P) (fit_superellipsoid.hpp), bit for bit, with std::pow only on a few points.
// For an integer power 2n <= 16 a first pass evaluates every level by repeated multiplication:
// each term then differs from std::pow's by a relative 2n eps at most (eps = 2^-53), the sum by
// about 8 (2n) eps relative, so the point where max_level's maximum is attained has a fast level
// within 1e-9 (relative) of the fast maximum. max_level itself then runs on those candidates
// only: the same function on a subset holding the arg max, the same value. Any other exponent,
// or a non-finite fast maximum, takes max_level over all of P.
struct LevelScratch {
  std::vector<double> fast;
  std::vector<Vec> candidates;
};

double exact_max_level(const SuperEllipsoid& se, const std::vector<Vec>& P, LevelScratch& scratch) {
  const double two_n = 2.0 * se.exponent;
  const int k = static_cast<int>(two_n);
  if (!(two_n == k && k >= 2 && k <= 16)) return max_level(se, P);
  auto power = [k](double r) { return whole_power(r, static_cast<unsigned>(k)); };
  std::vector<double>& fast = scratch.fast;
  fast.resize(P.size());
  double top = 0.0;
  for (std::size_t i = 0; i < P.size(); ++i) {
    const Vec q = se.local(P[i]).cwiseQuotient(se.semi_axes).cwiseAbs();
    fast[i] = power(q[0]) + power(q[1]) + power(q[2]);
    top = std::max(top, fast[i]);
  }
  if (!std::isfinite(top)) return max_level(se, P);
  const double threshold = top * (1.0 - 1e-9);
  scratch.candidates.clear();
  for (std::size_t i = 0; i < P.size(); ++i)
    if (fast[i] >= threshold) scratch.candidates.push_back(P[i]);
  return max_level(se, scratch.candidates);
}

ClusterFit fit_one(const std::vector<Vec>& S, const Vec& normal, const std::vector<Vec>& E,
                   const FitOptions& fo, const ProxyFitOptions& po) {
  std::vector<Vec> H;
  for (int i : convex_hull_vertices(E)) H.push_back(E[i]);
  MinAxesOptions mo{fo.min_semi_axis, 1e-10, fo.level_margin};
  mo.exact = fo.exact_axes;
  const PaperPose pp = paper_pose(S, normal, fo.thickness);
  const double n0 = std::clamp(fo.paper_exponent, 1.0, std::max(1.0, fo.max_exponent));
  ClusterFit c;
  double best = std::numeric_limits<double>::infinity();
  auto eval = [&](const Mat& R) {
    ++c.solves;
    const MinAxesResult m = min_volume_axes(H, pp.center, R, n0, mo);
    if (m.status == MinAxesResult::Status::optimal && m.log_volume < best) {
      best = m.log_volume;
      c.shape.center = pp.center;
      c.shape.rotation = R;
      c.shape.semi_axes = m.semi_axes;
      c.shape.exponent = n0;
    }
  };
  // Optimal mode's first grid: 24 angles i h, h = (pi/2) / 24; here every (24 / rotations)-th.
  const int grid = 24;
  const double h = 0.5 * M_PI / grid;
  for (int i = 0; i < grid; i += grid / po.rotations)
    eval(Mat(pp.rotation * Eigen::AngleAxisd(i * h, Vec::UnitZ()).toRotationMatrix()));
  if (po.pca) {
    Vec mean;
    eval(detail::pca_axes(H, mean));
  }
  if (!std::isfinite(best)) return c;
  // fit_envelope's guarantee: samples and enclosure set, scaled up if rounding left one out.
  // Without cover radius or faces E is S itself (enclosure_sets): one pass then, same value.
  const bool e_is_s = E.size() == S.size() && std::equal(S.begin(), S.end(), E.begin());
  LevelScratch scratch;
  for (int pass = 0; pass < 5; ++pass) {
    const double ws = exact_max_level(c.shape, S, scratch);
    c.worst = e_is_s ? ws : std::max(ws, exact_max_level(c.shape, E, scratch));
    if (c.worst <= 1.0 - fo.level_margin) break;
    c.shape.semi_axes *= std::pow(c.worst / (1.0 - fo.level_margin), 0.5 / c.shape.exponent) * (1.0 + 1e-13);
  }
  c.ok = c.worst <= 1.0 - fo.level_margin && c.shape.semi_axes.allFinite();
  return c;
}

}  // namespace

FitEnvelopeResult fit_envelope_proxy(const std::vector<Vec>& points, const std::vector<Vec>& normals,
                                     const std::vector<int>& labels, const FitEnvelopeOptions& opt,
                                     const ProxyFitOptions& proxy) {
  if (proxy.rotations < 1 || 24 % proxy.rotations != 0)
    throw std::invalid_argument("fit_envelope_proxy: rotations must divide 24, got " +
                                std::to_string(proxy.rotations));
  if (!(opt.fit.thickness >= 0.0) || !std::isfinite(opt.fit.thickness))
    throw std::invalid_argument("fit_envelope: thickness must be > 0, got " +
                                std::to_string(opt.fit.thickness));
  // Checks sizes, labels, cover radius and faces exactly as fit_envelope; the same clusters and
  // thickness rule (the optimal fit's, never paper's error).
  std::vector<std::vector<Vec>> sets = enclosure_sets(points, normals, labels, opt);
  const detail::Clusters cl = detail::gather_clusters(points, normals, labels, sets);
  const std::vector<int>& keys = cl.keys;
  const auto &S = cl.samples, &E = cl.enclose;
  const auto& cn = cl.normals;
  FitEnvelopeResult r;
  FitOptions fo = opt.fit;
  fo.method = FitMethod::optimal;
  fo.thickness = r.thickness = detail::resolve_thickness(points, normals, fo, r.thickness_measured);
  const std::size_t K = keys.size();
  std::vector<ClusterFit> fits(K);
  std::vector<std::exception_ptr> errors(K);
  auto one = [&](std::size_t k) {
    try {
      fits[k] = fit_one(S[k], cn[k], E[k], fo, proxy);
    } catch (...) {
      errors[k] = std::current_exception();
    }
  };
  if (opt.parallel)
    tbb::parallel_for(std::size_t(0), K, one);  // per-cluster slots: scheduling cannot matter
  else
    for (std::size_t k = 0; k < K; ++k) one(k);
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  r.status = FitEnvelopeResult::Status::ok;
  for (std::size_t k = 0; k < K; ++k) {
    const ClusterFit& f = fits[k];
    if (!f.ok) {
      r.status = FitEnvelopeResult::Status::cannot_enclose;
      r.message = "cluster " + std::to_string(keys[k]) + ": the proxy fit cannot enclose its points";
    }
    r.max_level = std::max(r.max_level, f.worst);
    r.superellipsoids.push_back(f.shape);
    r.labels.push_back(keys[k]);
    r.points.push_back(static_cast<long>(S[k].size()));
    r.faces.push_back(0);
    r.total_volume += f.shape.volume();
    r.evaluations += f.solves;
  }
  r.stages = {r.total_volume, r.total_volume, r.total_volume, r.total_volume, r.total_volume, r.total_volume, r.total_volume};
  return r;
}

}  // namespace fg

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

ClusterFit fit_one(const std::vector<Vec>& S, const Vec& normal, const std::vector<Vec>& E,
                   const FitOptions& fo, const ProxyFitOptions& po) {
  std::vector<Vec> H;
  for (int i : convex_hull_vertices(E)) H.push_back(E[i]);
  const MinAxesOptions mo = detail::axes_options(fo);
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
  for (int pass = 0; pass < 5; ++pass) {
    const double ws = max_level(c.shape, S);
    c.worst = e_is_s ? ws : std::max(ws, max_level(c.shape, E));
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

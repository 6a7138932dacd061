#include "envelope/fit_proxy.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>

#include "envelope/convex_hull.hpp"
#include "envelope/min_volume_axes.hpp"
#include "envelope/thickness.hpp"

namespace fg {
namespace {

using Vec = Eigen::Vector3d;
using Mat = Eigen::Matrix3d;

// The next four mirror fit_envelope.cpp / fit_superellipsoid.cpp (private there) operation for
// operation, so that the proxy's poses are bit-identical to poses the optimal fit evaluates; the
// upper-bound test (fit_proxy_test) fails if they drift apart.
Vec cluster_normal(const std::vector<Vec>& N) {
  Vec sum = Vec::Zero();
  Mat outer = Mat::Zero();
  for (const auto& n : N) sum += n, outer += n * n.transpose();
  const Vec mean = sum / static_cast<double>(N.size());
  if (mean.norm() >= 0.5) return mean.normalized();  // eq. 6
  Eigen::SelfAdjointEigenSolver<Mat> es(outer);
  Vec v = es.eigenvectors().col(2).normalized();
  if (v.dot(sum) < 0.0) v = -v;
  return v;
}

bool spans_plane(const std::vector<Vec>& P) {
  Vec mean = Vec::Zero();
  for (const auto& p : P) mean += p;
  mean /= static_cast<double>(P.size());
  Mat C = Mat::Zero();
  for (const auto& p : P) C += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Mat> es(C);
  const Vec ev = es.eigenvalues();
  return ev[2] > 0.0 && ev[1] > 1e-12 * ev[2];
}

struct Pose {
  Vec center;
  Mat rotation;
};

// Eqs. 9-12.
Pose paper_pose(const std::vector<Vec>& samples, const Vec& normal, double t) {
  Vec mean = Vec::Zero();
  Vec lo = samples[0], hi = samples[0];
  for (const auto& p : samples) mean += p, lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  mean /= static_cast<double>(samples.size());
  std::size_t near = 0;
  for (std::size_t i = 1; i < samples.size(); ++i)
    if ((samples[i] - mean).squaredNorm() < (samples[near] - mean).squaredNorm()) near = i;
  Pose pp;
  const Vec Z = normal.normalized();
  pp.center = samples[near] - 0.5 * t * Z;  // eq. 9
  const Vec ext = hi - lo;
  Vec X = ext.x() >= ext.y() ? Vec::UnitX() : Vec::UnitY();
  Vec Xt = X - X.dot(Z) * Z;  // eq. 10
  if (Xt.norm() < 1e-6) {
    X = ext.x() >= ext.y() ? Vec::UnitY() : Vec::UnitX();
    Xt = X - X.dot(Z) * Z;
  }
  Xt.normalize();
  const Vec Yt = Z.cross(Xt);  // eq. 11
  pp.rotation.col(0) = Xt;     // eq. 12
  pp.rotation.col(1) = Yt;
  pp.rotation.col(2) = Z;
  return pp;
}

Mat right_handed(Mat R) {
  for (int j = 0; j < 3; ++j) R.col(j).normalize();
  if (R.determinant() < 0) R.col(1) = -R.col(1);
  R.col(1) = (R.col(1) - R.col(1).dot(R.col(0)) * R.col(0)).normalized();
  R.col(2) = R.col(0).cross(R.col(1));
  return R;
}

Mat pca_axes(const std::vector<Vec>& P) {
  Vec mean = Vec::Zero();
  for (const auto& p : P) mean += p;
  mean /= static_cast<double>(P.size());
  Mat C = Mat::Zero();
  for (const auto& p : P) C += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Mat> es(C);
  Mat R;
  R.col(0) = es.eigenvectors().col(2);
  R.col(1) = es.eigenvectors().col(1);
  R.col(2) = es.eigenvectors().col(0);
  return right_handed(R);
}

struct ClusterFit {
  SuperEllipsoid shape;
  double worst = std::numeric_limits<double>::infinity();
  int solves = 0;
  bool ok = false;
};

ClusterFit fit_one(const std::vector<Vec>& S, const Vec& normal, const std::vector<Vec>& E, const FitOptions& fo,
                   const ProxyFitOptions& po) {
  std::vector<Vec> H;
  for (int i : convex_hull_vertices(E)) H.push_back(E[i]);
  const MinAxesOptions mo{fo.min_semi_axis, 1e-10, fo.level_margin};
  const Pose pp = paper_pose(S, normal, fo.thickness);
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
  if (po.pca) eval(pca_axes(H));
  if (!std::isfinite(best)) return c;
  // fit_envelope's guarantee: samples and enclosure set, scaled up if rounding left one out.
  for (int pass = 0; pass < 5; ++pass) {
    c.worst = std::max(max_level(c.shape, S), max_level(c.shape, E));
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
    throw std::invalid_argument("fit_envelope_proxy: rotations must divide 24, got " + std::to_string(proxy.rotations));
  if (!(opt.fit.thickness >= 0.0) || !std::isfinite(opt.fit.thickness))
    throw std::invalid_argument("fit_envelope: thickness must be > 0, got " + std::to_string(opt.fit.thickness));
  // Checks sizes, labels, cover radius and faces exactly as fit_envelope.
  std::vector<std::vector<Vec>> sets = enclosure_sets(points, normals, labels, opt);
  std::map<int, std::vector<std::size_t>> members;
  for (std::size_t i = 0; i < points.size(); ++i) members[labels[i]].push_back(i);
  std::vector<int> keys;
  std::vector<std::vector<Vec>> S, E;
  std::vector<Vec> cn;
  for (const auto& [l, idx] : members) {
    std::vector<Vec> s, nn;
    for (std::size_t i : idx) s.push_back(points[i]), nn.push_back(normals[i]);
    if (s.size() < 3 || !spans_plane(s))
      throw std::invalid_argument("cluster " + std::to_string(l) + ": " + std::to_string(s.size()) +
                                  " points: a single point or collinear, nothing to fit");
    keys.push_back(l);
    cn.push_back(cluster_normal(nn));
    S.push_back(std::move(s));
    E.push_back(std::move(sets[l]));
  }
  FitEnvelopeResult r;
  FitOptions fo = opt.fit;
  fo.method = FitMethod::optimal;
  if (fo.thickness > 0.0) {
    r.thickness = fo.thickness;
  } else {  // fit_envelope's rule for the non-paper modes
    const ThicknessResult t = measure_thickness(points, normals);
    if (t.status == ThicknessResult::Status::ok) {
      r.thickness = t.thickness;
      r.thickness_measured = true;
    } else {
      Vec lo = points[0], hi = points[0];
      for (const auto& p : points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
      r.thickness = std::max(1e-9, 1e-3 * (hi - lo).norm());
    }
    fo.thickness = r.thickness;
  }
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
  r.stages = {r.total_volume, r.total_volume, r.total_volume, r.total_volume, r.total_volume};
  return r;
}

}  // namespace fg

#include "envelope/fit/fit_envelope.hpp"

#include <pthread.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <exception>
#include <functional>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

#include "envelope/fit/cover_hexagon.hpp"
#include "envelope/fit/thickness.hpp"
#include "fit_common.hpp"

namespace fg {

namespace detail {

Eigen::Vector3d mode_free_cluster_normal(const std::vector<Eigen::Vector3d>& N) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  for (const auto& n : N) sum += n, outer += n * n.transpose();
  const Eigen::Vector3d mean = sum / static_cast<double>(N.size());
  if (mean.norm() >= 0.5) return mean.normalized();  // eq. 6
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(outer);
  Eigen::Vector3d v = es.eigenvectors().col(2).normalized();
  if (v.dot(sum) < 0.0) v = -v;
  return v;
}

bool spans_plane(const std::vector<Eigen::Vector3d>& P) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : P) mean += p;
  mean /= static_cast<double>(P.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& p : P) C += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  const Eigen::Vector3d ev = es.eigenvalues();
  return ev[2] > 0.0 && ev[1] > 1e-12 * ev[2];
}

Clusters gather_clusters(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                         const std::vector<int>& labels, std::vector<std::vector<Eigen::Vector3d>>& sets) {
  // By label, ascending, points in input order (labels are >= 0: checked by the callers).
  std::size_t L = 0;
  for (int l : labels) L = std::max(L, static_cast<std::size_t>(l) + 1);
  std::vector<std::size_t> count(L, 0);
  for (int l : labels) ++count[static_cast<std::size_t>(l)];
  std::vector<std::vector<Eigen::Vector3d>> ps(L), ns(L);
  for (std::size_t l = 0; l < L; ++l) ps[l].reserve(count[l]), ns[l].reserve(count[l]);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto l = static_cast<std::size_t>(labels[i]);
    ps[l].push_back(points[i]), ns[l].push_back(normals[i]);
  }
  Clusters c;
  for (std::size_t lu = 0; lu < L; ++lu) {
    if (count[lu] == 0) continue;
    const int l = static_cast<int>(lu);
    std::vector<Eigen::Vector3d> s = std::move(ps[lu]), nn = std::move(ns[lu]);
    if (s.size() < 3 || !spans_plane(s))
      throw std::invalid_argument("cluster " + std::to_string(l) + ": " + std::to_string(s.size()) +
                                  " points: a single point or collinear, nothing to fit");
    c.keys.push_back(l);
    c.normals.push_back(mode_free_cluster_normal(nn));
    c.samples.push_back(std::move(s));
    c.enclose.push_back(std::move(sets[l]));
  }
  return c;
}

double resolve_thickness(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                         const FitOptions& fit, bool& measured) {
  measured = false;
  if (fit.thickness > 0.0) return fit.thickness;
  const ThicknessResult t = measure_thickness(points, normals);
  if (t.status == ThicknessResult::Status::ok) {
    measured = true;
    return t.thickness;
  }
  if (fit.method == FitMethod::paper)
    throw std::invalid_argument("thickness: cannot be measured from this cloud (no opposite face): give a thickness");
  Eigen::Vector3d lo = points[0], hi = points[0];
  for (const auto& p : points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  return std::max(1e-9, 1e-3 * (hi - lo).norm());
}

}  // namespace detail

namespace {

void check_inputs(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                  const std::vector<int>& labels, const FitEnvelopeOptions& opt) {
  const std::size_t n = points.size();
  if (n == 0) throw std::invalid_argument("fit_envelope: empty cloud");
  if (normals.size() != n || labels.size() != n)
    throw std::invalid_argument("fit_envelope: points, normals and labels differ in length");
  if (!(opt.cover_radius >= 0.0) || !std::isfinite(opt.cover_radius))
    throw std::invalid_argument("fit_envelope: cover_radius must be >= 0");
  if (!(opt.refine_min_gain >= 0.0 && opt.refine_min_gain < 1.0))
    throw std::invalid_argument("fit_envelope: refine_min_gain must be in [0, 1)");
  if (opt.faces && opt.cover_radius > 0.0)
    throw std::invalid_argument("fit_envelope: cover_radius must be 0 when the faces are given (they are enclosed exactly)");
  for (std::size_t i = 0; i < n; ++i)
    if (labels[i] < 0)
      throw std::invalid_argument("vertex " + std::to_string(i) + ": label " + std::to_string(labels[i]) +
                                  " (unassigned point: every point must belong to a cluster)");
}

}  // namespace

std::vector<int> face_owners(const std::vector<Eigen::Vector3d>& points, const std::vector<int>& labels,
                             const std::vector<std::array<int, 3>>& faces) {
  const std::size_t n = labels.size();
  if (points.size() != n) throw std::invalid_argument("face_owners: points and labels differ in length");
  int max_label = -1;
  for (std::size_t i = 0; i < n; ++i) {
    if (labels[i] < 0)
      throw std::invalid_argument("vertex " + std::to_string(i) + ": label " + std::to_string(labels[i]) +
                                  " (unassigned point: every point must belong to a cluster)");
    max_label = std::max(max_label, labels[i]);
  }
  // Cluster centroids of the own points, only needed for three-way ties.
  std::vector<Eigen::Vector3d> centroid;
  std::vector<int> owner(faces.size(), -1);
  for (std::size_t f = 0; f < faces.size(); ++f) {
    for (int v : faces[f])
      if (v < 0 || static_cast<std::size_t>(v) >= n)
        throw std::invalid_argument("face " + std::to_string(f) + ": vertex index " + std::to_string(v) +
                                    " out of range (" + std::to_string(n) + " points)");
    const int a = labels[faces[f][0]], b = labels[faces[f][1]], c = labels[faces[f][2]];
    if (a == b || a == c) {
      owner[f] = a;
      continue;
    }
    if (b == c) {
      owner[f] = b;
      continue;
    }
    if (centroid.empty()) {
      centroid.assign(static_cast<std::size_t>(max_label) + 1, Eigen::Vector3d::Zero());
      std::vector<double> count(centroid.size(), 0.0);
      for (std::size_t i = 0; i < n; ++i) centroid[labels[i]] += points[i], count[labels[i]] += 1.0;
      for (std::size_t l = 0; l < centroid.size(); ++l)
        if (count[l] > 0) centroid[l] /= count[l];
    }
    const Eigen::Vector3d g = (points[faces[f][0]] + points[faces[f][1]] + points[faces[f][2]]) / 3.0;
    int best = -1;
    double best_d = 0.0;
    for (int l : {a, b, c}) {
      const double d = (centroid[l] - g).squaredNorm();
      if (best < 0 || d < best_d || (d == best_d && l < best)) best = l, best_d = d;
    }
    owner[f] = best;
  }
  return owner;
}

namespace {

// enclosure_sets on checked inputs, also handing back the face owners it found (empty without
// faces), which fit_envelope counts per cluster.
std::vector<std::vector<Eigen::Vector3d>> build_sets(const std::vector<Eigen::Vector3d>& points,
                                                     const std::vector<Eigen::Vector3d>& normals,
                                                     const std::vector<int>& labels, const FitEnvelopeOptions& opt,
                                                     std::vector<int>& owner) {
  const int max_label = *std::max_element(labels.begin(), labels.end());
  std::vector<std::vector<Eigen::Vector3d>> sets(static_cast<std::size_t>(max_label) + 1);
  const std::size_t n = points.size();
  if (opt.cover_radius > 0.0) {
    for (std::size_t i = 0; i < n; ++i)
      for (const auto& c : cover_hexagon(points[i], normals[i], opt.cover_radius)) sets[labels[i]].push_back(c);
    return sets;
  }
  for (std::size_t i = 0; i < n; ++i) sets[labels[i]].push_back(points[i]);
  if (!opt.faces) return sets;
  owner = face_owners(points, labels, *opt.faces);
  // A foreign vertex joins its owner's set once (the first face that brings it).
  std::set<std::pair<int, int>> added;
  for (std::size_t f = 0; f < owner.size(); ++f)
    for (int v : (*opt.faces)[f])
      if (labels[v] != owner[f] && added.emplace(owner[f], v).second) sets[owner[f]].push_back(points[v]);
  return sets;
}

}  // namespace

std::vector<std::vector<Eigen::Vector3d>> enclosure_sets(const std::vector<Eigen::Vector3d>& points,
                                                         const std::vector<Eigen::Vector3d>& normals,
                                                         const std::vector<int>& labels,
                                                         const FitEnvelopeOptions& opt) {
  check_inputs(points, normals, labels, opt);
  std::vector<int> owner;
  return build_sets(points, normals, labels, opt, owner);
}

namespace {

// one(k) for k in [0, K): each in its own thread (large stack, as a precaution for CGAL's hull on
// big near-coplanar hexagon sets) when parallel; results go to per-cluster slots only, so
// scheduling cannot change them.
void for_each_cluster(std::size_t K, bool parallel, const std::function<void(std::size_t)>& one) {
  if (parallel) {
    std::vector<pthread_t> th(K);
    std::vector<std::function<void()>> jobs(K);
    pthread_attr_t attr;
    pthread_attr_init(&attr);
    pthread_attr_setstacksize(&attr, std::size_t(512) << 20);
    auto entry = [](void* p) -> void* {
      (*static_cast<std::function<void()>*>(p))();
      return nullptr;
    };
    std::vector<char> started(K, 0);
    for (std::size_t k = 0; k < K; ++k) {
      jobs[k] = [&, k] { one(k); };
      started[k] = pthread_create(&th[k], &attr, entry, &jobs[k]) == 0;
      if (!started[k]) one(k);
    }
    for (std::size_t k = 0; k < K; ++k)
      if (started[k]) pthread_join(th[k], nullptr);
    pthread_attr_destroy(&attr);
  } else {
    for (std::size_t k = 0; k < K; ++k) one(k);
  }
}

const SuperEllipsoid* known_shape(const std::vector<KnownFit>* known, std::uint64_t digest) {
  if (known)
    for (const auto& k : *known)
      if (k.digest == digest) return &k.shape;
  return nullptr;
}

// The elements of the cloud (one point, its hexagon corners, or a mesh triangle), their owner
// slots, Lloyd on volume over them (refine_partition.cpp), then the clusters' sets, counts and
// shapes replaced by the refined ones. The enclosure sets become the points of the owned
// elements (with faces: the vertices of the owned triangles, and any point on no triangle).
void refine_clusters(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                     const std::vector<int>& labels, const std::vector<int>& face_owner, const FitEnvelopeOptions& opt,
                     const FitOptions& fo, const std::vector<int>& keys, detail::Clusters& cl,
                     std::vector<FitResult>& fits, std::vector<long>& points_of, std::vector<long>& faces_of,
                     FitEnvelopeResult& r) {
  for (const auto& f : fits)
    if (f.status != FitResult::Status::ok) return;
  const std::size_t K = keys.size(), n = points.size();
  std::vector<int> slot(static_cast<std::size_t>(keys.back()) + 1, -1);
  for (std::size_t k = 0; k < K; ++k) slot[keys[k]] = static_cast<int>(k);
  detail::ElementSets el;
  std::vector<int> owner;
  el.start.push_back(0);
  auto close = [&](int o) { owner.push_back(o), el.start.push_back(static_cast<int>(el.index.size())); };
  if (opt.cover_radius > 0.0) {
    for (std::size_t i = 0; i < n; ++i) {
      for (const auto& c : cover_hexagon(points[i], normals[i], opt.cover_radius))
        el.index.push_back(static_cast<int>(el.pool.size())), el.pool.push_back(c);
      close(slot[labels[i]]);
    }
  } else {
    el.pool = points;
    std::vector<char> on_face(n, 0);
    if (opt.faces)
      for (std::size_t f = 0; f < opt.faces->size(); ++f) {
        for (int v : (*opt.faces)[f]) el.index.push_back(v), on_face[v] = 1;
        close(slot[face_owner[f]]);
      }
    for (std::size_t i = 0; i < n; ++i)
      if (!on_face[i]) el.index.push_back(static_cast<int>(i)), close(slot[labels[i]]);
  }
  std::vector<SuperEllipsoid> shapes;
  for (const auto& f : fits) shapes.push_back(f.shape);
  r.unrefined_volume = 0.0;
  for (const auto& s : shapes) r.unrefined_volume += s.volume();
  const detail::RefineStats st =
      detail::refine_partition(el, owner, shapes, cl.normals, fo, opt.refine, opt.parallel, opt.merge_split, opt.shift,
                               opt.refine_min_gain);
  r.refine_rounds = st.iterations, r.refine_moves = st.moved, r.merge_splits = st.merge_splits, r.shifts = st.shifts;
  r.shift_screens = st.shift_screens, r.shift_screens_reused = st.shift_screens_reused;
  // New sets (each pool point once per cluster), counts and shapes.
  std::vector<std::vector<Eigen::Vector3d>> sets(K);
  std::vector<std::vector<char>> seen(K, std::vector<char>(el.pool.size(), 0));
  std::fill(points_of.begin(), points_of.end(), 0L);
  std::fill(faces_of.begin(), faces_of.end(), 0L);
  const std::size_t faces = opt.faces ? opt.faces->size() : 0;
  for (std::size_t e = 0; e < owner.size(); ++e) {
    const int k = owner[e];
    if (e < faces) ++faces_of[k];
    if (opt.cover_radius > 0.0) ++points_of[k];
    for (int j = el.start[e]; j < el.start[e + 1]; ++j)
      if (!seen[k][el.index[j]]) {
        seen[k][el.index[j]] = 1, sets[k].push_back(el.pool[el.index[j]]);
        if (opt.cover_radius == 0.0) ++points_of[k];
      }
  }
  for (std::size_t k = 0; k < K; ++k) {
    cl.samples[k] = sets[k];
    cl.enclose[k] = std::move(sets[k]);
    fits[k].shape = shapes[k];
  }
}

}  // namespace

FitEnvelopeResult fit_envelope(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                               const std::vector<int>& labels, const FitEnvelopeOptions& opt) {
  check_inputs(points, normals, labels, opt);
  if (!(opt.fit.thickness >= 0.0) || !std::isfinite(opt.fit.thickness))
    throw std::invalid_argument("fit_envelope: thickness must be > 0, got " + std::to_string(opt.fit.thickness));
  std::vector<int> owner;
  std::vector<std::vector<Eigen::Vector3d>> sets = build_sets(points, normals, labels, opt, owner);
  std::vector<long> owned(sets.size(), 0);
  for (int o : owner) ++owned[o];
  detail::Clusters cl = detail::gather_clusters(points, normals, labels, sets);
  const std::vector<int>& keys = cl.keys;
  auto &S = cl.samples, &E = cl.enclose;
  const auto& cn = cl.normals;
  std::vector<long> faces_of;
  for (int l : keys) faces_of.push_back(owned[l]);

  FitEnvelopeResult r;
  FitOptions fo = opt.fit;
  fo.thickness = r.thickness = detail::resolve_thickness(points, normals, opt.fit, r.thickness_measured);

  const std::size_t K = keys.size();
  std::vector<FitResult> fits(K);
  std::vector<std::exception_ptr> errors(K);
  std::vector<KnownFit> fitted(K);
  std::vector<char> reused(K, 0);
  auto one = [&](std::size_t k) {
    try {
      fitted[k].digest = cluster_digest(S[k], cn[k], E[k], fo);
      if (const SuperEllipsoid* known = known_shape(opt.known, fitted[k].digest)) {
        FitResult c;
        c.shape = *known;
        c.max_level = max_level(c.shape, E[k]);
        if (c.max_level <= 1.0 - fo.level_margin) c.status = FitResult::Status::ok, fits[k] = c, reused[k] = 1;
      }
      if (!reused[k]) fits[k] = fit_superellipsoid(S[k], cn[k], E[k], fo);
      fitted[k].shape = fits[k].shape;
    } catch (...) {
      errors[k] = std::current_exception();
    }
  };
  for_each_cluster(K, opt.parallel, one);
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  for (char u : reused) r.reused += u;
  r.fitted = std::move(fitted);
  std::vector<long> points_of(K);
  for (std::size_t k = 0; k < K; ++k) points_of[k] = static_cast<long>(S[k].size());
  if (opt.refine > 0 && fo.method == FitMethod::optimal && K > 1) {
    refine_clusters(points, normals, labels, owner, opt, fo, keys, cl, fits, points_of, faces_of, r);
    if (r.refine_moves > 0 || r.merge_splits > 0 || r.shifts > 0) r.fitted.clear();
  }

  r.status = FitEnvelopeResult::Status::ok;
  for (std::size_t k = 0; k < K; ++k) {
    FitResult& f = fits[k];
    SuperEllipsoid se = f.shape;
    // The guarantee, on the values as they will be written: samples and the enclosure set.
    // With faces the enclosed points are the mesh vertices that fg-verify certifies with the same
    // margin (certify_margin 1e-9) but sigma evaluated in another order: inflate to twice the
    // margin so that rounding cannot lose the vertices the fit made active.
    const double target = 1.0 - (opt.faces ? 2.0 : 1.0) * fo.level_margin;
    double worst = 0.0;
    // Samples that open the enclosure set (no cover hexagons) are in its maximum already.
    const bool s_in_e = S[k].size() <= E[k].size() && std::equal(S[k].begin(), S[k].end(), E[k].begin());
    for (int pass = 0; pass < 5; ++pass) {
      worst = s_in_e ? max_level(se, E[k]) : std::max(max_level(se, S[k]), max_level(se, E[k]));
      if (worst <= target) break;
      se.semi_axes *= std::pow(worst / target, 0.5 / se.exponent) * (1.0 + 1e-13);
    }
    if (f.status != FitResult::Status::ok || worst > 1.0 - fo.level_margin || !se.semi_axes.allFinite()) {
      r.status = FitEnvelopeResult::Status::cannot_enclose;
      r.message = "cluster " + std::to_string(keys[k]) + ": the fit cannot enclose its points (level " +
                  std::to_string(worst) + ")";
    }
    r.max_level = std::max(r.max_level, worst);
    r.superellipsoids.push_back(se);
    r.labels.push_back(keys[k]);
    r.points.push_back(points_of[k]);
    r.faces.push_back(faces_of[k]);
    r.total_volume += se.volume();
    r.stages.paper_pose += f.stages.paper_pose;
    r.stages.about_normal += f.stages.about_normal;
    r.stages.full_rotation += f.stages.full_rotation;
    r.stages.centre += f.stages.centre;
    r.stages.exponent += f.stages.exponent;
    r.stages.best_baseline += f.stages.best_baseline;
    r.stages.kept += f.stages.kept;
    r.evaluations += f.evaluations;
  }
  return r;
}

}  // namespace fg

#include "envelope/fit/fit_superellipsoid.hpp"

#include <CGAL/Approximate_min_ellipsoid_d.h>
#include <CGAL/Approximate_min_ellipsoid_d_traits_3.h>
#include <CGAL/Cartesian_d.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/MP_Float.h>
#include <CGAL/Min_sphere_of_points_d_traits_3.h>
#include <CGAL/Min_sphere_of_spheres_d.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <nlopt.hpp>
#include <stdexcept>

#include "envelope/fit/convex_hull.hpp"
#include "envelope/fit/min_volume_axes.hpp"
#include "fit_common.hpp"

namespace fg {

namespace detail {

using Vec = Eigen::Vector3d;
using Mat = Eigen::Matrix3d;

Mat right_handed(Mat R) {
  for (int j = 0; j < 3; ++j) R.col(j).normalize();
  if (R.determinant() < 0) R.col(1) = -R.col(1);
  // Re-orthonormalise (Gram-Schmidt keeps X~ and the plane of X~, Y~).
  R.col(1) = (R.col(1) - R.col(1).dot(R.col(0)) * R.col(0)).normalized();
  R.col(2) = R.col(0).cross(R.col(1));
  return R;
}

PaperPose paper_pose(const std::vector<Vec>& samples, const Vec& normal, double t) {
  Vec mean = Vec::Zero();
  Vec lo = samples[0], hi = samples[0];
  for (const auto& p : samples) mean += p, lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  mean /= static_cast<double>(samples.size());
  std::size_t near = 0;
  for (std::size_t i = 1; i < samples.size(); ++i)
    if ((samples[i] - mean).squaredNorm() < (samples[near] - mean).squaredNorm()) near = i;
  PaperPose pp;
  const Vec Z = normal.normalized();
  pp.center = samples[near] - 0.5 * t * Z;  // eq. 9
  const Vec ext = hi - lo;
  Vec X = ext.x() >= ext.y() ? Vec::UnitX() : Vec::UnitY();
  Vec Xt = X - X.dot(Z) * Z;  // eq. 10
  if (Xt.norm() < 1e-6) {     // normal along the chosen world axis: take the other one
    X = ext.x() >= ext.y() ? Vec::UnitY() : Vec::UnitX();
    Xt = X - X.dot(Z) * Z;
  }
  Xt.normalize();
  const Vec Yt = Z.cross(Xt);  // eq. 11
  pp.rotation.col(0) = Xt;     // eq. 12, as columns (formats/README.md)
  pp.rotation.col(1) = Yt;
  pp.rotation.col(2) = Z;
  return pp;
}

Mat pca_axes(const std::vector<Vec>& P, Vec& mean) {
  mean.setZero();
  for (const auto& p : P) mean += p;
  mean /= static_cast<double>(P.size());
  Mat C = Mat::Zero();
  for (const auto& p : P) C += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Mat> es(C);
  Mat R;
  R.col(0) = es.eigenvectors().col(2);  // largest spread -> X~
  R.col(1) = es.eigenvectors().col(1);
  R.col(2) = es.eigenvectors().col(0);  // smallest -> Z~ (the normal of a flat cluster)
  return right_handed(R);
}

}  // namespace detail

double max_level(const SuperEllipsoid& se, const std::vector<Eigen::Vector3d>& points) {
  // The plain maximum of se.level over the points (a NaN level ignored, 0 when there is none),
  // the level evaluated only at the points whose upper bound (detail::LevelBounds) reaches T,
  // the largest lower bound, and the running maximum: the point of the maximum has a level >= T
  // and above every other level, so it is among them. The same value, bit for bit.
  double m = 0.0;
  const detail::LevelBounds lb(se);
  if (!lb.usable()) {
    for (const auto& p : points) m = std::max(m, se.level(p));
    return m;
  }
  thread_local std::vector<double> upper;
  upper.resize(points.size());
  double T = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    double lo;
    lb.bounds(points[i], lo, upper[i]);
    T = std::max(T, lo);  // a NaN bound is ignored
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double cut = std::max(T, m);  // below the running maximum: skipped too
    // A cut far above the bounds' absolute rounding at underflow; a NaN bound: evaluated.
    if (cut > 1e-200 && upper[i] < cut) continue;
    m = std::max(m, se.level(points[i]));
  }
  return m;
}

namespace {

using Vec = Eigen::Vector3d;
using Mat = Eigen::Matrix3d;
using detail::paper_pose;
using detail::PaperPose;
using detail::pca_axes;
using detail::right_handed;
using detail::axes_options;

constexpr double kConvergedStep = 1e-9;  // log-volume: a search step run to convergence

Mat exp_rot(const Mat& R0, const double* w) {
  const Vec v(w[0], w[1], w[2]);
  const double a = v.norm();
  if (a == 0.0) return R0;
  return right_handed(R0 * Eigen::AngleAxisd(a, v / a).toRotationMatrix());
}

// hull: convex_hull_vertices(enclose), when the caller has it already (nullptr: computed here).
FitResult fit_paper(const std::vector<Vec>& samples, const Vec& normal, const std::vector<Vec>& enclose,
                    const FitOptions& opt, const std::vector<int>* known_hull = nullptr) {
  const PaperPose pp = paper_pose(samples, normal, opt.thickness);
  const double n = opt.paper_exponent, two_n = 2.0 * n;
  Vec lo = enclose[0], hi = enclose[0];
  for (const auto& p : enclose) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Vec h = 0.5 * (hi - lo);
  const double a0 = std::max(opt.min_semi_axis, h.cwiseProduct(pp.rotation.col(0)).norm());
  const double b0 = std::max(opt.min_semi_axis, h.cwiseProduct(pp.rotation.col(1)).norm());
  double zmax = 0.0;
  for (const auto& p : enclose) zmax = std::max(zmax, std::abs(pp.rotation.col(2).dot(p - pp.center)));
  const double c = std::max({opt.thickness * opt.c_scale, std::pow(2.0, 1.0 / two_n) * zmax, opt.min_semi_axis});
  SuperEllipsoid se;
  se.center = pp.center;
  se.rotation = pp.rotation;
  se.exponent = n;
  double sx = 1.0, sy = 1.0;  // sigma_x, sigma_y of eq. 14
  FitResult r;
  const std::vector<int> own_hull = known_hull ? std::vector<int>{} : convex_hull_vertices(enclose);
  const std::vector<int>& hull = known_hull ? *known_hull : own_hull;
  for (int it = 0; it < 200000; ++it) {
    se.semi_axes = Vec(sx * a0, sy * b0, c);  // eq. 13
    double worst = -1.0;
    int out = -1;
    for (int i : hull) {
      const double l = se.level(enclose[i]);
      if (l > worst) worst = l, out = i;
    }
    if (worst <= 1.0 - opt.level_margin) {
      r.status = FitResult::Status::ok;
      break;
    }
    const Vec d = enclose[out] - se.center;
    // Eq. 13 compares the projections; measured in semi-axis units (|q_x|/a vs |q_y|/b) so that
    // growing the chosen axis always lowers this point's level (raw projections can pick an axis
    // whose growth never encloses it when a0 >> b0: the loop would not end).
    if (std::abs(d.dot(se.rotation.col(0))) / se.semi_axes[0] >= std::abs(d.dot(se.rotation.col(1))) / se.semi_axes[1])
      sx += opt.rho;  // eq. 14
    else
      sy += opt.rho;
  }
  r.shape = se;
  r.max_level = max_level(se, enclose);
  r.stages.paper_pose = r.stages.about_normal = r.stages.full_rotation = r.stages.centre = r.stages.exponent =
      se.volume();
  return r;
}

// The inner exact solve, remembering the best enclosing pose it has seen.
struct Search {
  const std::vector<Vec>& H;
  MinAxesOptions mo;
  double max_exponent;
  double ftol;  // a search step stops when it gains less than this in log-volume
  int evaluations = 0;
  double best = std::numeric_limits<double>::infinity();
  SuperEllipsoid best_se;

  Search(const std::vector<Vec>& h, const MinAxesOptions& m, double nmax, double step_tolerance)
      : H(h), mo(m), max_exponent(nmax), ftol(step_tolerance) {}

  void keep_binding(const MinAxesResult& m) {
    double top = 0.0;
    for (double l : m.multipliers) top = std::max(top, l);
    binding.clear();
    for (std::size_t i = 0; i < m.active.size(); ++i)
      if (m.multipliers[i] > 1e-6 * top) binding.push_back(m.active[i]);
  }

  // The previous solve's binding points start the next one's constraint set: the poses an
  // outer search visits are close, so their active sets mostly agree (min_volume_axes.hpp).
  std::vector<int> binding;

  double eval(const Vec& c, const Mat& R, double n) {
    ++evaluations;
    if (!(n >= 1.0) || !c.allFinite()) return 1e300;
    MinAxesOptions o = mo;
    o.start = &binding;
    const MinAxesResult m = min_volume_axes(H, c, R, n, o);
    if (m.status != MinAxesResult::Status::optimal) return 1e300;
    keep_binding(m);
    if (m.log_volume < best) {
      best = m.log_volume;
      best_se.center = c;
      best_se.rotation = R;
      best_se.semi_axes = m.semi_axes;
      best_se.exponent = n;
    }
    return m.log_volume;
  }
};

// Local derivative-free minimisation with NLopt (deterministic BOBYQA); f may be called with
// any x inside the bounds. Returns nothing: the Search keeps the best.
void nlopt_min(int dim, std::vector<double> x, const std::vector<double>& lo, const std::vector<double>& hi,
               const std::vector<double>& step, int maxeval, double ftol,
               const std::function<double(const double*)>& f) {
  nlopt::opt o(nlopt::LN_BOBYQA, static_cast<unsigned>(dim));
  o.set_lower_bounds(lo);
  o.set_upper_bounds(hi);
  o.set_initial_step(step);
  o.set_maxeval(maxeval);
  o.set_xtol_rel(1e-7);
  o.set_ftol_abs(ftol);
  auto thunk = [](const std::vector<double>& v, std::vector<double>&, void* d) -> double {
    return (*static_cast<const std::function<double(const double*)>*>(d))(v.data());
  };
  o.set_min_objective(thunk, const_cast<std::function<double(const double*)>*>(&f));
  double fv = 0.0;
  try {
    o.optimize(x, fv);
  } catch (const std::exception&) {  // roundoff/forced stop: the best point is kept anyway
  }
}

// Rotation, centre and exponent polish of `s.best_se` (the steps of optimal mode).
void polish_rotation(Search& s, int maxeval) {
  const SuperEllipsoid st = s.best_se;
  nlopt_min(3, {0, 0, 0}, {-0.8, -0.8, -0.8}, {0.8, 0.8, 0.8}, {0.05, 0.05, 0.05}, maxeval, s.ftol,
            [&](const double* w) { return s.eval(st.center, exp_rot(st.rotation, w), st.exponent); });
}
void polish_centre(Search& s, int maxeval) {
  const SuperEllipsoid st = s.best_se;
  nlopt_min(3, {0, 0, 0}, {-0.5, -0.5, -0.5}, {0.5, 0.5, 0.5}, {0.02, 0.02, 0.02}, maxeval, s.ftol, [&](const double* d) {
    const Vec c = st.center + st.rotation * Vec(d[0], d[1], d[2]).cwiseProduct(st.semi_axes);
    return s.eval(c, st.rotation, st.exponent);
  });
}
void polish_exponent(Search& s, int steps) {
  const SuperEllipsoid st = s.best_se;
  // Golden section on [1, nmax] (log-volume is smooth in n), keeping the best seen.
  double a = 1.0, b = std::max(1.0, s.max_exponent);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = b - g * (b - a), x2 = a + g * (b - a);
  double f1 = s.eval(st.center, st.rotation, x1), f2 = s.eval(st.center, st.rotation, x2);
  for (int i = 0; i < steps; ++i) {
    if (f1 <= f2) {
      b = x2, x2 = x1, f2 = f1, x1 = b - g * (b - a), f1 = s.eval(st.center, st.rotation, x1);
    } else {
      a = x1, x1 = x2, f1 = f2, x2 = a + g * (b - a), f2 = s.eval(st.center, st.rotation, x2);
    }
  }
  s.eval(st.center, st.rotation, a);
  s.eval(st.center, st.rotation, b);
}
void polish_joint(Search& s, int maxeval) {
  const SuperEllipsoid st = s.best_se;
  const double nmax = std::max(1.0, s.max_exponent);
  nlopt_min(7, {0, 0, 0, 0, 0, 0, st.exponent}, {-0.3, -0.3, -0.3, -0.3, -0.3, -0.3, 1.0},
            {0.3, 0.3, 0.3, 0.3, 0.3, 0.3, std::max(nmax, 1.0 + 1e-9)}, {0.02, 0.02, 0.02, 0.01, 0.01, 0.01, 0.1},
            maxeval, s.ftol, [&](const double* x) {
              const Mat R = exp_rot(st.rotation, x);
              const Vec c = st.center + st.rotation * Vec(x[3], x[4], x[5]).cwiseProduct(st.semi_axes);
              return s.eval(c, R, std::clamp(x[6], 1.0, nmax));
            });
}

// Rotation and centre together at the exponent of `s.best_se` (mvse).
void polish_pose(Search& s, int maxeval) {
  const SuperEllipsoid st = s.best_se;
  nlopt_min(6, {0, 0, 0, 0, 0, 0}, {-0.3, -0.3, -0.3, -0.3, -0.3, -0.3}, {0.3, 0.3, 0.3, 0.3, 0.3, 0.3},
            {0.02, 0.02, 0.02, 0.01, 0.01, 0.01}, maxeval, s.ftol, [&](const double* x) {
              const Mat R = exp_rot(st.rotation, x);
              const Vec c = st.center + st.rotation * Vec(x[3], x[4], x[5]).cwiseProduct(st.semi_axes);
              return s.eval(c, R, st.exponent);
            });
}

FitResult finish(Search& s, const std::vector<Vec>& enclose, const FitOptions& opt) {
  FitResult r;
  r.shape = s.best_se;
  r.evaluations = s.evaluations;
  // The guarantee over the full set (the solves saw hull vertices only).
  for (int pass = 0; pass < 5; ++pass) {
    r.max_level = max_level(r.shape, enclose);
    if (r.max_level <= 1.0 - opt.level_margin) {
      r.status = FitResult::Status::ok;
      break;
    }
    r.shape.semi_axes *= std::pow(r.max_level / (1.0 - opt.level_margin), 0.5 / r.shape.exponent) * (1.0 + 1e-13);
  }
  return r;
}

// The optimal search from the paper pose (eqs. 9-12): rotation about the normal (grid over
// [0, pi/2), a quarter turn swaps a and b, then golden section), full rotation from that optimum
// and from PCA axes (best kept), centre, exponent, joint polish. `st` gets the stage volumes.
void search_from_paper_pose(Search& s, const std::vector<Vec>& samples, const Vec& normal, const FitOptions& opt,
                            FitStages& st) {
  const PaperPose pp = paper_pose(samples, normal, opt.thickness);
  const double n0 = std::clamp(opt.paper_exponent, 1.0, std::max(1.0, opt.max_exponent));
  st.paper_pose = std::exp(s.eval(pp.center, pp.rotation, n0));
  auto rz = [&](double th) { return Mat(pp.rotation * Eigen::AngleAxisd(th, Vec::UnitZ()).toRotationMatrix()); };
  const int grid = 24;
  const double h = 0.5 * M_PI / grid;
  int bi = 0;
  double bf = std::numeric_limits<double>::infinity();
  for (int i = 0; i < grid; ++i) {
    const double f = s.eval(pp.center, rz(i * h), n0);
    if (f < bf) bf = f, bi = i;
  }
  {
    double a = (bi - 1) * h, b = (bi + 1) * h;
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = b - g * (b - a), x2 = a + g * (b - a);
    double f1 = s.eval(pp.center, rz(x1), n0), f2 = s.eval(pp.center, rz(x2), n0);
    for (int i = 0; i < 20; ++i) {
      if (f1 <= f2)
        b = x2, x2 = x1, f2 = f1, x1 = b - g * (b - a), f1 = s.eval(pp.center, rz(x1), n0);
      else
        a = x1, x1 = x2, f1 = f2, x2 = a + g * (b - a), f2 = s.eval(pp.center, rz(x2), n0);
    }
  }
  st.about_normal = std::exp(s.best);
  {
    const SuperEllipsoid from_normal = s.best_se;
    polish_rotation(s, opt.evaluations);
    const double fa = s.best;
    Vec mean;
    const Mat Rp = pca_axes(s.H, mean);
    Search t{s.H, s.mo, opt.max_exponent, s.ftol};
    t.eval(from_normal.center, Rp, n0);
    polish_rotation(t, opt.evaluations);
    s.evaluations += t.evaluations;
    if (t.best < fa) s.best = t.best, s.best_se = t.best_se;
  }
  st.full_rotation = std::exp(s.best);
  polish_centre(s, opt.evaluations);
  st.centre = std::exp(s.best);
  polish_exponent(s, 24);
  polish_joint(s, 2 * opt.evaluations);
  st.exponent = std::exp(s.best);
}

FitResult fit_sphere(const std::vector<Vec>& enclose, const std::vector<Vec>& H, const FitOptions& opt);
FitResult fit_mvse(const std::vector<Vec>& enclose, const std::vector<Vec>& H, const FitOptions& opt);
FitResult fit_mvee(const std::vector<Vec>& enclose, const std::vector<Vec>& H, const FitOptions& opt);

// The vertices of the convex hull of `enclose` (convex_hull_vertices), as points; `index` gets
// their indices into enclose when not null.
std::vector<Vec> hull_points(const std::vector<Vec>& enclose, std::vector<int>* index = nullptr) {
  std::vector<int> idx = convex_hull_vertices(enclose);
  std::vector<Vec> H;
  H.reserve(idx.size());
  for (int i : idx) H.push_back(enclose[static_cast<std::size_t>(i)]);
  if (index) *index = std::move(idx);
  return H;
}

// Optimal mode: the pose-and-shape problem (centre, full rotation, semi-axes, n) searched from
// the paper pose AND from the best of the baselines (paper, mvse, sphere: each a point of the
// same search space), and the smallest enclosing result of all of them kept. So optimal is never
// larger than any baseline on the same cluster, by construction, not by luck of the
// start. Ties go to the earlier candidate (own search, seeded search, paper, mvse, sphere).
// The search (rotation, centre, n, joint) started from a given shape; the shape's own volume at
// its pose is the first evaluation, so the result is never larger than it.
FitResult search_from_shape(const std::vector<Vec>& H, const MinAxesOptions& mo, const SuperEllipsoid& b,
                            const std::vector<Vec>& enclose, const FitOptions& opt, bool full) {
  Search t{H, mo, opt.max_exponent, opt.step_tolerance};
  t.eval(b.center, b.rotation, std::clamp(b.exponent, 1.0, std::max(1.0, opt.max_exponent)));
  if (full) {
    polish_rotation(t, opt.evaluations);
    polish_centre(t, opt.evaluations);
    polish_exponent(t, 24);
  }
  polish_joint(t, 2 * opt.evaluations);
  return finish(t, enclose, opt);
}

// A shape as a finished candidate (its own semi-axes, checked over `enclose`; `level`:
// max_level(se, enclose) when known, < 0 to compute it).
FitResult as_candidate(const SuperEllipsoid& se, const std::vector<Vec>& enclose, const FitOptions& opt,
                       double level = -1.0) {
  FitResult r;
  r.shape = se;
  r.max_level = level >= 0.0 ? level : max_level(se, enclose);
  if (r.max_level <= 1.0 - opt.level_margin) r.status = FitResult::Status::ok;
  return r;
}

FitResult fit_optimal(const std::vector<Vec>& samples, const Vec& normal, const std::vector<Vec>& enclose,
                      const FitOptions& opt) {
  std::vector<int> hull;
  const std::vector<Vec> H = hull_points(enclose, &hull);
  const MinAxesOptions mo = axes_options(opt);
  std::vector<FitResult> cand;
  FitStages st;
  int evals = 0;
  if (opt.warm_start) {
    cand.push_back(search_from_shape(H, mo, *opt.warm_start, enclose, opt, !opt.warm_start_only));
    cand.push_back(as_candidate(*opt.warm_start, enclose, opt, opt.warm_start_level));
    evals += cand.front().evaluations;
  }
  if (!opt.warm_start || !opt.warm_start_only) {
    Search s{H, mo, opt.max_exponent, opt.step_tolerance};
    search_from_paper_pose(s, samples, normal, opt, st);
    cand.push_back(finish(s, enclose, opt));
    evals += cand.back().evaluations;

    std::vector<FitResult> base = {fit_paper(samples, normal, enclose, opt, &hull), fit_mvse(enclose, H, opt),
                                   fit_sphere(enclose, H, opt)};
    const FitResult* seed = nullptr;
    for (const auto& b : base) {
      evals += b.evaluations;
      if (b.status == FitResult::Status::ok && (!seed || b.shape.volume() < seed->shape.volume())) seed = &b;
    }
    if (seed) {
      cand.push_back(search_from_shape(H, mo, seed->shape, enclose, opt, true));
      evals += cand.back().evaluations;
    }
    st.best_baseline = seed ? seed->shape.volume() : 0.0;
    for (auto& b : base) cand.push_back(std::move(b));
  }
  std::size_t best = cand.size();
  for (std::size_t i = 0; i < cand.size(); ++i)
    if (cand[i].status == FitResult::Status::ok && (best == cand.size() || cand[i].shape.volume() < cand[best].shape.volume()))
      best = i;
  FitResult r = best < cand.size() ? cand[best] : cand[0];
  r.evaluations = evals;
  st.kept = r.shape.volume();
  r.stages = st;
  return r;
}

// An ellipsoid (n = 1) scaled up until it holds every point of `enclose` within the level margin
// (its level falls as 1 / scale^2; at most 5 passes, status ok once it holds), as a finished
// result whose every stage is its volume: the sphere and mvee baselines.
FitResult scaled_to_enclose(const SuperEllipsoid& se, const std::vector<Vec>& enclose, const FitOptions& opt) {
  FitResult r;
  r.shape = se;
  for (int pass = 0; pass < 5; ++pass) {
    r.max_level = max_level(r.shape, enclose);
    if (r.max_level <= 1.0 - opt.level_margin) {
      r.status = FitResult::Status::ok;
      break;
    }
    r.shape.semi_axes *= std::sqrt(r.max_level / (1.0 - opt.level_margin)) * (1.0 + 1e-13);
  }
  const double v = r.shape.volume();
  r.stages = {v, v, v, v, v, v, v};
  return r;
}

// H: the hull vertices of enclose (hull_points).
FitResult fit_sphere(const std::vector<Vec>& enclose, const std::vector<Vec>& H, const FitOptions& opt) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Traits = CGAL::Min_sphere_of_points_d_traits_3<K, double>;
  using MS = CGAL::Min_sphere_of_spheres_d<Traits>;
  std::vector<K::Point_3> pts;
  for (const auto& p : H) pts.emplace_back(p.x(), p.y(), p.z());
  MS ms(pts.begin(), pts.end());
  Vec c;
  auto it = ms.center_cartesian_begin();
  for (int j = 0; j < 3; ++j, ++it) c[j] = CGAL::to_double(*it);
  const double rad = std::max(opt.min_semi_axis, CGAL::to_double(ms.radius()));
  SuperEllipsoid se;
  se.center = c;
  se.rotation.setIdentity();
  se.semi_axes = Vec::Constant(rad);
  se.exponent = 1.0;
  return scaled_to_enclose(se, enclose, opt);
}

// CGAL Approximate_min_ellipsoid_d (eps 0.01) of the hull vertices H: centre, axes (columns,
// longest first, right-handed) and semi-axis lengths. False when H is flat or too small.
bool cgal_min_ellipsoid(const std::vector<Vec>& H, Vec& c, Mat& R, Vec& lengths) {
  if (H.size() < 4) return false;
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Traits = CGAL::Approximate_min_ellipsoid_d_traits_3<K, CGAL::MP_Float>;
  using AME = CGAL::Approximate_min_ellipsoid_d<Traits>;
  std::vector<K::Point_3> pts;
  for (const auto& p : H) pts.emplace_back(p.x(), p.y(), p.z());
  Traits traits;
  AME ame(0.01, pts.begin(), pts.end(), traits);
  if (!ame.is_full_dimensional()) return false;
  auto ci = ame.center_cartesian_begin();
  for (int j = 0; j < 3; ++j, ++ci) c[j] = *ci;
  auto li = ame.axes_lengths_begin();
  std::vector<std::pair<double, Vec>> ax;
  for (int k = 0; k < 3; ++k, ++li) {
    Vec d;
    auto di = ame.axis_direction_cartesian_begin(k);
    for (int j = 0; j < 3; ++j, ++di) d[j] = *di;
    ax.emplace_back(*li, d);
  }
  std::sort(ax.begin(), ax.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
  for (int k = 0; k < 3; ++k) R.col(k) = ax[k].second, lengths[k] = ax[k].first;
  R = right_handed(R);
  return true;
}

// Khachiyan's algorithm for the minimum-volume enclosing ellipsoid of H (Todd and Yildirim's
// rank-one update form, tolerance on the step): weights u on the points, centre c = sum u_i p_i,
// shape A = (sum u_i p_i p_i^T - c c^T)^-1 / 3. False for a flat set (singular moments).
bool khachiyan_mvee(const std::vector<Vec>& H, Vec& c, Mat& R, Vec& semi_axes) {
  const std::size_t m = H.size();
  if (m < 4) return false;
  using V4 = Eigen::Vector4d;
  std::vector<V4> Q(m);
  for (std::size_t i = 0; i < m; ++i) Q[i] << H[i], 1.0;
  std::vector<double> u(m, 1.0 / static_cast<double>(m));
  for (int it = 0; it < 100000; ++it) {
    Eigen::Matrix4d X = Eigen::Matrix4d::Zero();
    for (std::size_t i = 0; i < m; ++i) X.noalias() += u[i] * Q[i] * Q[i].transpose();
    bool invertible = false;
    Eigen::Matrix4d Xi;
    X.computeInverseWithCheck(Xi, invertible, 0.0);
    if (!invertible) return false;
    std::size_t j = 0;
    double Mj = -1.0;
    for (std::size_t i = 0; i < m; ++i) {
      const double Mi = Q[i].dot(Xi * Q[i]);
      if (Mi > Mj) Mj = Mi, j = i;
    }
    const double step = (Mj - 4.0) / (4.0 * (Mj - 1.0));
    if (!(step > 1e-7)) break;
    for (auto& w : u) w *= 1.0 - step;
    u[j] += step;
  }
  c.setZero();
  Mat S = Mat::Zero();
  for (std::size_t i = 0; i < m; ++i) c += u[i] * H[i], S += u[i] * H[i] * H[i].transpose();
  S -= c * c.transpose();
  Eigen::SelfAdjointEigenSolver<Mat> es(S);  // A = S^-1 / 3: the same axes, lengths sqrt(3 eig)
  if (!(es.eigenvalues().minCoeff() > 0.0)) return false;
  for (int k = 0; k < 3; ++k) {  // longest first
    R.col(k) = es.eigenvectors().col(2 - k);
    semi_axes[k] = std::sqrt(3.0 * es.eigenvalues()[2 - k]);
  }
  R = right_handed(R);
  return true;
}

// The outside anchor: a plain minimum-volume enclosing ellipsoid (n = 1) of the
// cluster, Khachiyan's algorithm (khachiyan_mvee) to a step below 1e-7, scaled up only as far as
// needed to hold every point with the margin (a flat set: exact axes at the PCA pose). Our own
// code standing in for CGAL's Approximate_min_ellipsoid_d (docs/envelope.md); about 1 s per
// 20k cloud (thin clusters need many of Khachiyan's first-order steps).
FitResult fit_mvee(const std::vector<Vec>& enclose, const std::vector<Vec>& H, const FitOptions& opt) {
  Vec c, len;
  Mat R;
  SuperEllipsoid se;
  se.exponent = 1.0;
  if (khachiyan_mvee(H, c, R, len)) {
    se.center = c, se.rotation = R, se.semi_axes = len.cwiseMax(opt.min_semi_axis);
  } else {
    Vec mean;
    se.rotation = pca_axes(H, mean), se.center = mean;
    const MinAxesResult m = min_volume_axes(H, mean, se.rotation, 1.0, axes_options(opt));
    se.semi_axes = m.semi_axes;
  }
  return scaled_to_enclose(se, enclose, opt);
}

FitResult fit_mvse(const std::vector<Vec>& enclose, const std::vector<Vec>& H, const FitOptions& opt) {
  // The baseline as defined: every search step to convergence (not optimal's step tolerance).
  Search s{H, axes_options(opt), opt.max_exponent, kConvergedStep};
  Vec mean, len;
  Mat R = pca_axes(H, mean);
  Vec c = mean;
  {
    Vec c2;
    Mat R2;
    if (cgal_min_ellipsoid(H, c2, R2, len)) c = c2, R = R2;
  }
  // The paper's MVSE baseline optimises "centre, rotation and semi-axes" (the paper's
  // section V contrasts it with the proposed method, which "only considers the semi-axis length
  // optimization"): the shape parameter is not a variable. Our reading: n is fixed at the paper's
  // shape parameter (eq. 7, n >= 2; --exponent, the same n the paper mode uses), so the
  // comparison isolates clustering and pose. The exponent search is ours (optimal mode).
  const double n = std::max(1.0, opt.paper_exponent);
  s.eval(c, R, n);
  polish_rotation(s, opt.evaluations);
  polish_centre(s, opt.evaluations);
  polish_pose(s, 2 * opt.evaluations);
  FitResult r = finish(s, enclose, opt);
  const double v = r.shape.volume();
  r.stages = {v, v, v, v, v, v, v};
  return r;
}

}  // namespace

FitResult fit_superellipsoid(const std::vector<Vec>& samples, const Vec& normal, const std::vector<Vec>& enclose,
                             const FitOptions& opt) {
  if (samples.empty() || enclose.empty()) throw std::invalid_argument("fit_superellipsoid: empty cluster");
  const bool needs_t = opt.method == FitMethod::paper || opt.method == FitMethod::optimal;
  if (needs_t && !(opt.thickness > 0.0 && std::isfinite(opt.thickness)))
    throw std::invalid_argument("fit_superellipsoid: thickness must be > 0");
  if (!(opt.max_exponent >= 1.0) || !(opt.paper_exponent >= 1.0) || !(opt.rho > 0.0) || !(opt.c_scale > 0.0) ||
      !(opt.min_semi_axis > 0.0) || !(opt.step_tolerance > 0.0 && opt.step_tolerance < 1.0))
    throw std::invalid_argument(
        "fit_superellipsoid: exponents must be >= 1, rho, c_scale, min_semi_axis > 0, step_tolerance in (0, 1)");
  if (!(normal.norm() > 0.5)) throw std::invalid_argument("fit_superellipsoid: cluster normal has length 0");
  switch (opt.method) {
    case FitMethod::paper: return fit_paper(samples, normal, enclose, opt);
    case FitMethod::optimal: return fit_optimal(samples, normal, enclose, opt);
    case FitMethod::sphere: return fit_sphere(enclose, hull_points(enclose), opt);
    case FitMethod::mvse: return fit_mvse(enclose, hull_points(enclose), opt);
    case FitMethod::mvee: return fit_mvee(enclose, hull_points(enclose), opt);
  }
  return {};
}

}  // namespace fg

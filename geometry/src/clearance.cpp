#include "geometry/clearance.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace fg {
namespace {

struct Vertex {
  Eigen::Vector3d w, a, b;  // w = a - b
};

// Closest point of conv(simplex) to the origin by trying every face (<= 15 subsets): the
// answer is the affine projection of the origin onto the face whose barycentric coordinates
// are all positive, with the smallest norm. Brute force is robust and the simplex is tiny.
// Keeps only the vertices of the face attained; returns the barycentric weights.
std::vector<double> closest_on_simplex(std::vector<Vertex>& s, Eigen::Vector3d& v) {
  const int m = int(s.size());
  double best = std::numeric_limits<double>::infinity();
  int best_mask = 0;
  std::vector<double> best_lambda;
  for (int mask = 1; mask < (1 << m); ++mask) {
    std::vector<int> idx;
    for (int i = 0; i < m; ++i)
      if (mask & (1 << i)) idx.push_back(i);
    const int k = int(idx.size());
    std::vector<double> lambda(std::size_t(k), 1.0);
    Eigen::Vector3d p = s[idx[0]].w;
    if (k > 1) {
      Eigen::MatrixXd D(3, k - 1);
      for (int j = 1; j < k; ++j) D.col(j - 1) = s[idx[j]].w - s[idx[0]].w;
      const Eigen::MatrixXd G = D.transpose() * D;
      Eigen::FullPivLU<Eigen::MatrixXd> lu(G);
      if (lu.rank() < k - 1) continue;
      const Eigen::VectorXd mu = lu.solve(-D.transpose() * s[idx[0]].w);
      double sum = 0.0;
      bool ok = true;
      for (int j = 1; j < k; ++j) {
        lambda[std::size_t(j)] = mu[j - 1];
        sum += mu[j - 1];
        if (!(mu[j - 1] > 0.0)) ok = false;
      }
      lambda[0] = 1.0 - sum;
      if (!(lambda[0] > 0.0)) ok = false;
      if (!ok) continue;
      p = s[idx[0]].w + D * mu;
    }
    const double n = p.norm();
    if (n < best) {
      best = n;
      best_mask = mask;
      best_lambda = lambda;
      v = p;
    }
  }
  std::vector<Vertex> kept;
  for (int i = 0; i < m; ++i)
    if (best_mask & (1 << i)) kept.push_back(s[std::size_t(i)]);
  s.swap(kept);
  return best_lambda;
}

// GJK on A - B from the points a0 of A and b0 of B, given the support points of A and B (the
// farthest point along a direction); `tiny`: the length below which the origin counts as
// reached. r.status and the points as the public functions describe.
template <class SupportA, class SupportB>
void gjk(const SupportA& support_a, const SupportB& support_b, const Eigen::Vector3d& a0, const Eigen::Vector3d& b0,
         double tiny, const ClearanceOptions& opt, ClearanceResult& r) {
  std::vector<Vertex> simplex{{a0 - b0, a0, b0}};
  Eigen::Vector3d v = simplex[0].w;
  std::vector<double> lambda{1.0};
  double lower = 0.0;
  for (int it = 1; it <= opt.max_iterations; ++it) {
    r.iterations = it;
    const double vn = v.norm();
    if (vn <= tiny) {
      r.status = ClearanceResult::Status::intersecting;
      r.distance = r.lower_bound = 0.0;
      break;
    }
    Vertex x;
    x.a = support_a(-v);
    x.b = support_b(v);
    x.w = x.a - x.b;
    lower = std::max(lower, v.dot(x.w) / vn);
    r.distance = vn;
    r.lower_bound = std::max(0.0, lower);
    if (vn - lower <= opt.tolerance) {
      r.status = ClearanceResult::Status::separated;
      break;
    }
    bool repeated = false;
    for (const auto& s : simplex)
      if ((s.w - x.w).norm() <= tiny) repeated = true;
    if (repeated) {  // no progress possible at this precision
      r.status = ClearanceResult::Status::separated;
      break;
    }
    simplex.push_back(x);
    lambda = closest_on_simplex(simplex, v);
    if (simplex.size() == 4 || v.norm() <= tiny) {  // origin enclosed
      r.status = ClearanceResult::Status::intersecting;
      r.distance = r.lower_bound = 0.0;
      break;
    }
    if (it == opt.max_iterations) {
      r.status = ClearanceResult::Status::max_iterations;
      r.distance = v.norm();
    }
  }
  r.point_a.setZero();
  r.point_b.setZero();
  for (std::size_t i = 0; i < simplex.size(); ++i) {
    r.point_a += lambda[i] * simplex[i].a;
    r.point_b += lambda[i] * simplex[i].b;
  }
  if (r.status == ClearanceResult::Status::intersecting) r.point_b = r.point_a;
}

}  // namespace

ClearanceResult superellipsoid_clearance(const SuperEllipsoid& a, const SuperEllipsoid& b,
                                         const ClearanceOptions& opt) {
  ClearanceResult r;
  const double scale = std::max(a.semi_axes.maxCoeff(), b.semi_axes.maxCoeff());
  const double tiny = 1e-13 * std::max(scale, (a.center - b.center).norm());
  if (a.sigma(b.center) <= 0.0 || b.sigma(a.center) <= 0.0) {
    r.status = ClearanceResult::Status::intersecting;
    r.point_a = r.point_b = a.sigma(b.center) <= 0.0 ? b.center : a.center;
    return r;
  }
  gjk([&](const Eigen::Vector3d& d) { return a.support_point(d); },
      [&](const Eigen::Vector3d& d) { return b.support_point(d); }, a.center, b.center, tiny, opt, r);
  return r;
}

ClearanceResult segment_superellipsoid_clearance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                                 const SuperEllipsoid& b, const ClearanceOptions& opt) {
  ClearanceResult r;
  const double scale = std::max(b.semi_axes.maxCoeff(), (p1 - p0).norm());
  const double tiny = 1e-13 * std::max(scale, (0.5 * (p0 + p1) - b.center).norm());
  if (b.sigma(p0) <= 0.0 || b.sigma(p1) <= 0.0) {
    r.status = ClearanceResult::Status::intersecting;
    r.point_a = r.point_b = b.sigma(p0) <= 0.0 ? p0 : p1;
    return r;
  }
  gjk([&](const Eigen::Vector3d& d) { return d.dot(p1 - p0) > 0.0 ? p1 : p0; },
      [&](const Eigen::Vector3d& d) { return b.support_point(d); }, p0, b.center, tiny, opt, r);
  return r;
}

}  // namespace fg

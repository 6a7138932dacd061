#include "envelope/fit/min_volume_axes.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "geometry/whole_power.hpp"

#include "geometry/superellipsoid.hpp"

namespace fg {
namespace {

// max sum_j log u_j  s.t.  A_i . u <= 1 (rows of A), by the barrier method. A's columns each
// have a positive entry (the bound rows guarantee it), so the feasible set is bounded.
Eigen::Vector3d barrier_solve(const std::vector<Eigen::Vector3d>& A, double gap, int& steps,
                              std::vector<double>& lambda) {
  const std::size_t k = A.size();
  Eigen::Vector3d amax = Eigen::Vector3d::Zero();
  for (const auto& a : A) amax = amax.cwiseMax(a);
  Eigen::Vector3d u = (0.99 / 3.0) * amax.cwiseInverse();
  std::vector<double> s(k);
  auto value = [&](const Eigen::Vector3d& v, double t, double& f) {
    if ((v.array() <= 0.0).any()) return false;
    double acc = -t * (std::log(v[0]) + std::log(v[1]) + std::log(v[2]));
    for (std::size_t i = 0; i < k; ++i) {
      const double si = 1.0 - A[i].dot(v);
      if (!(si > 0.0)) return false;
      acc -= std::log(si);
    }
    f = acc;
    return true;
  };
  // value()'s domain test alone (no logarithms): the same answer as value() returning true.
  auto feasible = [&](const Eigen::Vector3d& v) {
    if ((v.array() <= 0.0).any()) return false;
    for (std::size_t i = 0; i < k; ++i)
      if (!(1.0 - A[i].dot(v) > 0.0)) return false;
    return true;
  };
  double t = 1.0;
  // Centring at fixed t is a deterministic map u -> u' (the Newton step and its line search
  // depend on u alone). Near the optimum at large t its steps fall to rounding, and the map then
  // repeats: a fixed point or a short cycle. Once the iterate equals one of the last kCycle,
  // every remaining iteration up to the limit would replay that cycle, so the final iterate is
  // read off it instead of being recomputed: the same u, bit for bit, as running them all.
  constexpr int kInner = 80, kCycle = 8;
  std::vector<Eigen::Vector3d> seen;
  seen.reserve(kInner + 1);
  for (int outer = 0; outer < 60; ++outer) {
    seen.assign(1, u);
    for (int it = 0; it < kInner; ++it) {
      Eigen::Vector3d g = -t * u.cwiseInverse();
      Eigen::Matrix3d H = (t * u.cwiseInverse().cwiseAbs2()).asDiagonal();
      for (std::size_t i = 0; i < k; ++i) {
        s[i] = 1.0 - A[i].dot(u);
        const double inv = 1.0 / s[i];
        g += inv * A[i];
        H.noalias() += (inv * inv) * A[i] * A[i].transpose();
      }
      const Eigen::Vector3d d = -H.llt().solve(g);
      const double dec = -g.dot(d);
      ++steps;
      if (!(dec > 1e-24)) break;
      double f0 = 0.0, f1 = 0.0;
      double step = 1.0;
      if (dec < 0.0625) {
        // Newton decrement below 1/4: the full step of a self-concordant function stays in the
        // domain and converges quadratically; no Armijo test (it would only see rounding here).
        while (step > 1e-20 && !feasible(u + step * d)) step *= 0.5;
      } else {
        value(u, t, f0);
        while (step > 1e-20 && !(value(u + step * d, t, f1) && f1 <= f0 - 0.25 * step * dec)) step *= 0.5;
      }
      if (step <= 1e-20) break;
      u += step * d;
      if (dec < 1e-18) break;
      seen.push_back(u);  // seen[i] = the iterate after i steps of this centring
      const int i = it + 1;
      int period = 0;
      for (int p = 1; p <= std::min(kCycle, i) && period == 0; ++p)
        if (seen[static_cast<std::size_t>(i - p)] == u) period = p;
      if (period > 0) {
        // seen[i] == seen[i - period]: from i - period on the iterates repeat with that period,
        // and the loop would stop after kInner steps, at the iterate of index kInner.
        const int start = i - period;
        u = seen[static_cast<std::size_t>(start + (kInner - start) % period)];
        steps += kInner - i;
        break;
      }
    }
    if (static_cast<double>(k) / t < gap) break;
    t *= 40.0;
  }
  lambda.resize(k);
  for (std::size_t i = 0; i < k; ++i) lambda[i] = 1.0 / (t * (1.0 - A[i].dot(u)));
  return u;
}

}  // namespace

MinAxesResult min_volume_axes(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& center,
                              const Eigen::Matrix3d& rotation, double exponent, const MinAxesOptions& opt) {
  if (points.empty()) throw std::invalid_argument("min_volume_axes: empty point set");
  if (!(exponent >= 1.0) || !std::isfinite(exponent))
    throw std::invalid_argument("min_volume_axes: exponent must be >= 1");
  const double two_n = 2.0 * exponent;
  const std::size_t m = points.size();
  std::vector<Eigen::Vector3d> q(m);
  double L = 0.0;
  for (std::size_t i = 0; i < m; ++i) {
    q[i] = (rotation.transpose() * (points[i] - center)).cwiseAbs();
    L = std::max(L, q[i].maxCoeff());
  }
  if (!(L > 0.0)) L = opt.min_semi_axis;
  std::vector<Eigen::Vector3d> W(m);
  // Powers by multiplication for a whole 2n (the paper's n = 2 and every exponent step that lands
  // on one): within a few ulps of std::pow, far below the level margin.
  const bool whole = two_n == std::floor(two_n) && two_n <= 16.0;
  const auto k2n = static_cast<unsigned>(two_n);
  const auto power = [&](double x) { return whole ? whole_power(x, k2n) : std::pow(x, two_n); };
  for (std::size_t i = 0; i < m; ++i)
    for (int j = 0; j < 3; ++j) W[i][j] = power(q[i][j] / L);
  const double umax = std::min(1e250, std::pow(L / opt.min_semi_axis, two_n));

  MinAxesResult r;
  r.scale = L;
  // Constraint generation: start from the extreme point of each axis and the largest rows.
  std::vector<int> S;
  auto add = [&](int i) {
    if (std::find(S.begin(), S.end(), i) == S.end()) S.push_back(i);
  };
  for (int j = 0; j < 3; ++j) {
    int best = 0;
    for (std::size_t i = 1; i < m; ++i)
      if (W[i][j] > W[best][j]) best = static_cast<int>(i);
    add(best);
  }
  if (opt.start)
    for (int i : *opt.start)
      if (i >= 0 && static_cast<std::size_t>(i) < m) add(i);
  Eigen::Vector3d u;
  std::vector<double> lev(m);
  std::vector<int> order(m);
  for (int round = 0; round < 200; ++round) {
    std::vector<Eigen::Vector3d> A;
    A.reserve(S.size() + 3);
    for (int i : S) A.push_back(W[i]);
    for (int j = 0; j < 3; ++j) A.push_back(Eigen::Vector3d::Unit(j) / umax);
    std::vector<double> lam;
    u = barrier_solve(A, opt.gap, r.newton_steps, lam);
    double worst = 0.0;
    for (std::size_t i = 0; i < m; ++i) worst = std::max(worst, lev[i] = W[i].dot(u));
    r.active = S;
    r.multipliers.assign(lam.begin(), lam.begin() + static_cast<long>(S.size()));
    if (worst <= 1.0 - 1e-13) break;
    // Add the most violated points (up to 8), in index order on ties.
    std::iota(order.begin(), order.end(), 0);
    const std::size_t take = std::min<std::size_t>(8, m);
    std::partial_sort(order.begin(), order.begin() + static_cast<long>(take), order.end(),
                      [&](int a, int b) { return lev[a] > lev[b] || (lev[a] == lev[b] && a < b); });
    std::size_t added = 0;
    for (std::size_t c = 0; c < take; ++c)
      if (lev[order[c]] > 1.0 - 1e-13 && std::find(S.begin(), S.end(), order[c]) == S.end()) add(order[c]), ++added;
    if (added == 0) break;
  }
  // Margin: scale u so that every level is <= 1 - margin, then verify at the semi-axes as
  // returned: the level of point i is sum_j W_ij (L / s_j)^(2n), the same sum as in metres up to
  // rounding (a few ulps per term), which the check's guard of 1e-12 (relative) covers.
  const double target = (1.0 - opt.level_margin) * (1.0 - 1e-12);
  double worst = 0.0;
  for (std::size_t i = 0; i < m; ++i) worst = std::max(worst, W[i].dot(u));
  if (worst > target) u *= target / worst;
  r.u = u;
  for (int j = 0; j < 3; ++j) r.semi_axes[j] = L * std::pow(u[j], -1.0 / two_n);
  for (int pass = 0; pass < 5; ++pass) {
    Eigen::Vector3d v;
    for (int j = 0; j < 3; ++j) v[j] = power(L / r.semi_axes[j]);
    double lv = 0.0;
    for (std::size_t i = 0; i < m; ++i) lv = std::max(lv, W[i].dot(v));
    if (lv <= target) {
      r.status = MinAxesResult::Status::optimal;
      break;
    }
    r.semi_axes *= std::pow(lv / target, 1.0 / two_n) * (1.0 + 1e-14);
  }
  if (!r.semi_axes.allFinite() || !(r.semi_axes.minCoeff() > 0.0)) r.status = MinAxesResult::Status::failed;
  r.log_volume = std::log(superellipsoid_volume(r.semi_axes[0], r.semi_axes[1], r.semi_axes[2], exponent));
  return r;
}

}  // namespace fg

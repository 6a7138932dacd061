#include "envelope/fit/min_volume_axes.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "geometry/whole_power.hpp"

#include "geometry/superellipsoid.hpp"

namespace fg {
namespace detail {

Eigen::Vector3d newton_direction(Eigen::Matrix3d H, const Eigen::Vector3d& g) {  // min_volume_axes.hpp
  double& l00 = H(0, 0);
  double &l10 = H(1, 0), &l11 = H(1, 1);
  double &l20 = H(2, 0), &l21 = H(2, 1), &l22 = H(2, 2);
  [&] {
    if (l00 <= 0.0) return;  // LLT's test (a NaN pivot goes on)
    l00 = std::sqrt(l00);
    l10 /= l00, l20 /= l00;
    const double x1 = l11 - l10 * l10;
    if (x1 <= 0.0) return;
    l11 = std::sqrt(x1);
    l21 = (l21 - l20 * l10) / l11;
    const double x2 = l22 - (l20 * l20 + l21 * l21);
    if (x2 <= 0.0) return;
    l22 = std::sqrt(x2);
  }();
  Eigen::Vector3d y;
  y[0] = g[0] / l00;
  y[1] = (g[1] - l10 * y[0]) / l11;
  y[2] = (g[2] - (l20 * y[0] + l21 * y[1])) / l22;
  Eigen::Vector3d x;
  x[2] = y[2] / l22;
  x[1] = (y[1] - l21 * x[2]) / l11;
  x[0] = (y[0] - (l10 * x[1] + l20 * x[2])) / l00;
  return -x;
}

}  // namespace detail

namespace {

// The maximiser of sum_j log u_j on {u : a_i . u = 1 for the rows i in S} (|S| = m <= 3) and
// its multipliers lam (1/u = sum lam_i a_i); true when it also satisfies the KKT conditions of
// the whole problem over A: u > 0, lam >= 0, every row at level <= 1 + 1e-12. The problem is
// concave, so such a point is its global optimum, exact to rounding.
//   m = 1: u_j = 1 / (3 a_j) (lam = 3);  m = 3: u = A_S^-1 1;
//   m = 2: u = p + s (a x b) on the line of the two planes, s the root of the strictly decreasing
//          sum_j v_j / (p_j + s v_j) in the bounded interval where u > 0 (Newton safeguarded by
//          bisection; an unbounded interval means S cannot be the active set).
bool optimum_on(const std::vector<Eigen::Vector3d>& A, const std::vector<int>& S, int m, Eigen::Vector3d& u,
                Eigen::Vector3d& lam) {
  using V = Eigen::Vector3d;
  if (m < 1 || m > 3) return false;  // an active set of 1 to 3 rows
  lam.setZero();
  if (m == 1) {
    const V& a = A[static_cast<std::size_t>(S[0])];
    if (!(a.minCoeff() > 0.0)) return false;
    u = (3.0 * a).cwiseInverse();
    lam[0] = 3.0;
  } else if (m == 2) {
    const V& a = A[static_cast<std::size_t>(S[0])];
    const V& b = A[static_cast<std::size_t>(S[1])];
    const V v = a.cross(b);
    const double aa = a.dot(a), ab = a.dot(b), bb = b.dot(b), det = aa * bb - ab * ab;
    if (!(v.norm() > 1e-12 * std::sqrt(aa * bb)) || !(det > 0.0)) return false;
    const V p = ((bb - ab) * a + (aa - ab) * b) / det;  // in span(a, b), a . p = b . p = 1
    double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
    for (int j = 0; j < 3; ++j) {
      if (v[j] > 0.0)
        lo = std::max(lo, -p[j] / v[j]);
      else if (v[j] < 0.0)
        hi = std::min(hi, -p[j] / v[j]);
      else if (!(p[j] > 0.0))
        return false;
    }
    if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi)) return false;
    double x = 0.5 * (lo + hi);
    for (int it = 0; it < 200; ++it) {
      double g = 0.0, h = 0.0;
      for (int j = 0; j < 3; ++j) {
        const double r = v[j] / (p[j] + x * v[j]);
        g += r, h += r * r;
      }
      if (g > 0.0)
        lo = x;
      else
        hi = x;
      double next = h > 0.0 ? x + g / h : 0.5 * (lo + hi);
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      if (next == x || g == 0.0) break;
      x = next;
    }
    u = p + x * v;
    const V g = u.cwiseInverse();  // in span(a, b) at the line's optimum
    const double ga = a.dot(g), gb = b.dot(g);
    lam[0] = (bb * ga - ab * gb) / det;
    lam[1] = (aa * gb - ab * ga) / det;
  } else {
    Eigen::Matrix3d M;
    for (int r = 0; r < 3; ++r) M.row(r) = A[static_cast<std::size_t>(S[static_cast<std::size_t>(r)])].transpose();
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(M);
    if (lu.rank() < 3) return false;
    u = lu.solve(V::Ones());
    lam = M.transpose().fullPivLu().solve(u.cwiseInverse());
  }
  if (!u.allFinite() || !(u.minCoeff() > 0.0) || !lam.allFinite()) return false;
  if (lam.head(m).minCoeff() < -1e-12 * lam.head(m).cwiseAbs().sum()) return false;
  // Stationarity, 1/u = sum lam_i a_i, to rounding (a line search that did not converge fails).
  V r = u.cwiseInverse();
  const double gn = r.norm();
  for (int i = 0; i < m; ++i) r -= lam[i] * A[static_cast<std::size_t>(S[static_cast<std::size_t>(i)])];
  if (!(r.norm() <= 1e-10 * gn)) return false;
  for (const auto& a : A)
    if (!(a.dot(u) <= 1.0 + 1e-12)) return false;
  return true;
}

// The exact finish of barrier_solve: the rows of smallest slack at the centred point u (the
// largest barrier multipliers: the top 1, 2, 3, ties to the lower index) tried as the active set
// on the rows scaled by amax (`scaled`, filled on first use); true with the optimum in `out` and
// its multipliers in `lambda` when one passes the KKT test. `s` is scratch of A's size. The
// scaling (u_j = v_j / amax_j: the same problem, as sum log u_j only shifts by a constant) makes
// the coordinates the test solves for of one magnitude whatever the semi-axes' ratios.
bool exact_finish(const std::vector<Eigen::Vector3d>& A, const Eigen::Vector3d& amax, const Eigen::Vector3d& u,
                  std::vector<Eigen::Vector3d>& scaled, std::vector<double>& s, std::vector<double>& lambda,
                  Eigen::Vector3d& out) {
  const std::size_t k = A.size();
  if (scaled.empty()) {
    scaled.resize(k);
    for (std::size_t i = 0; i < k; ++i) scaled[i] = A[i].cwiseQuotient(amax);
  }
  std::vector<int> order(k);
  std::iota(order.begin(), order.end(), 0);
  const std::size_t top = std::min<std::size_t>(3, k);
  for (std::size_t i = 0; i < k; ++i) s[i] = 1.0 - A[i].dot(u);
  std::partial_sort(order.begin(), order.begin() + static_cast<long>(top), order.end(),
                    [&](int a, int b) { return s[static_cast<std::size_t>(a)] < s[static_cast<std::size_t>(b)] ||
                                               (s[static_cast<std::size_t>(a)] == s[static_cast<std::size_t>(b)] && a < b); });
  Eigen::Vector3d ue, le;
  for (int m = 1; m <= static_cast<int>(top); ++m)
    if (optimum_on(scaled, order, m, ue, le)) {
      lambda.assign(k, 0.0);
      for (int i = 0; i < m; ++i) lambda[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])] = le[i];
      out = ue.cwiseQuotient(amax);
      return true;
    }
  return false;
}

// The rows of barrier_solve's problem, with their slacks and the Newton system. Axis rows: when
// the last three rows are e_j b_j (b_j > 0: min_volume_axes' bounds u_j <= 1 / b_j), their terms
// are formed without the products by zero. Those add +0 to sums that are never -0 (g starts at
// -t / u_j != 0 and gains terms >= 0, H at +0 and gains products >= 0), and a . v = b_j v_j
// exactly: the same bits, while every term is finite (else the row's general form, whose
// 0 x inf is NaN, is kept).
struct BarrierRows {
  const std::vector<Eigen::Vector3d>& A;
  std::size_t kg;  // rows [0, kg) general, [kg, A.size()) the axis rows
  Eigen::Vector3d b = Eigen::Vector3d::Zero();

  explicit BarrierRows(const std::vector<Eigen::Vector3d>& rows) : A(rows), kg(rows.size()) {
    const std::size_t k = A.size();
    if (k < 3) return;
    bool axis = true;
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d& a = A[k - 3 + static_cast<std::size_t>(j)];
      b[j] = a[j];
      axis = axis && b[j] > 0.0 && std::isfinite(b[j]) && a[(j + 1) % 3] == 0.0 && a[(j + 2) % 3] == 0.0;
    }
    if (axis) kg = k - 3;
  }

  // 1 - A_i . v
  double slack(std::size_t i, const Eigen::Vector3d& v) const {
    return i < kg ? 1.0 - A[i].dot(v) : 1.0 - b[static_cast<int>(i - kg)] * v[static_cast<int>(i - kg)];
  }

  // At u and t: the slacks s, the gradient g and the Hessian H (its lower triangle) of
  // -t sum_j log u_j - sum_i log s_i.
  void newton_system(const Eigen::Vector3d& u, double t, std::vector<double>& s, Eigen::Vector3d& g,
                     Eigen::Matrix3d& H) const {
    g = -t * u.cwiseInverse();
    H = (t * u.cwiseInverse().cwiseAbs2()).asDiagonal();
    const auto general_row = [&](std::size_t i, double inv) {
      g += inv * A[i];
      // (inv^2 a) a^T on the lower triangle only: the factorisation reads no other entry, and
      // each is the product the full outer product forms, (inv^2 a_r) a_c.
      const Eigen::Vector3d w = (inv * inv) * A[i];
      H(0, 0) += w[0] * A[i][0], H(1, 0) += w[1] * A[i][0], H(2, 0) += w[2] * A[i][0];
      H(1, 1) += w[1] * A[i][1], H(2, 1) += w[2] * A[i][1], H(2, 2) += w[2] * A[i][2];
    };
    for (std::size_t i = 0; i < kg; ++i) {
      s[i] = slack(i, u);
      general_row(i, 1.0 / s[i]);
    }
    for (std::size_t i = kg; i < A.size(); ++i) {  // the axis rows (above): one term each
      const int j = static_cast<int>(i - kg);
      s[i] = slack(i, u);
      const double inv = 1.0 / s[i];
      if (std::isfinite(inv * inv)) {
        g[j] += inv * b[j];
        H(j, j) += ((inv * inv) * b[j]) * b[j];
      } else {
        general_row(i, inv);
      }
    }
  }
};

// max sum_j log u_j  s.t.  A_i . u <= 1 (rows of A), by the barrier method. A's columns each
// have a positive entry (the bound rows guarantee it), so the feasible set is bounded.
// exact: after each centring, the rows of largest barrier multiplier (the top 1, 2, 3) are tried
// as the active set (optimum_on); the first that passes the KKT test is the exact optimum and
// ends the solve. Otherwise (or with exact off) the barrier runs to its duality gap.
Eigen::Vector3d barrier_solve(const std::vector<Eigen::Vector3d>& A, double gap, bool exact, int& steps,
                              std::vector<double>& lambda) {
  const std::size_t k = A.size();
  Eigen::Vector3d amax = Eigen::Vector3d::Zero();
  for (const auto& a : A) amax = amax.cwiseMax(a);
  Eigen::Vector3d u = (0.99 / 3.0) * amax.cwiseInverse();
  std::vector<double> s(k);
  const BarrierRows rows(A);
  // The barrier objective at v, false outside its domain (the domain is tested first, so that
  // a rejected trial step costs no logarithm). The last point it accepted and its value are
  // kept: the line search's accepted trial is the next iterate, whose value the next damped
  // step needs again (reused only when the iterate equals that point bit for bit, at the same t).
  Eigen::Vector3d last_v = Eigen::Vector3d::Constant(-1.0);
  double last_t = 0.0, last_f = 0.0;
  auto value = [&](const Eigen::Vector3d& v, double t, double& f) {
    if (t == last_t && v == last_v) {
      f = last_f;
      return true;
    }
    if ((v.array() <= 0.0).any()) return false;
    for (std::size_t i = 0; i < k; ++i) {
      s[i] = rows.slack(i, v);
      if (!(s[i] > 0.0)) return false;
    }
    double acc = -t * (std::log(v[0]) + std::log(v[1]) + std::log(v[2]));
    for (std::size_t i = 0; i < k; ++i) acc -= std::log(s[i]);
    f = acc;
    last_v = v, last_t = t, last_f = acc;
    return true;
  };
  // value()'s domain test alone (no logarithms): the same answer as value() returning true.
  auto feasible = [&](const Eigen::Vector3d& v) {
    if ((v.array() <= 0.0).any()) return false;
    for (std::size_t i = 0; i < k; ++i)
      if (!(rows.slack(i, v) > 0.0)) return false;
    return true;
  };
  double t = 1.0;
  // Centring at fixed t is a deterministic map u -> u' (the Newton step and its line search
  // depend on u alone). Near the optimum at large t its steps fall to rounding, and the map then
  // repeats: a fixed point or a short cycle. Once the iterate equals one of the last kCycle,
  // every remaining iteration up to the limit would replay that cycle, so the final iterate is
  // read off it instead of being recomputed: the same u, bit for bit, as running them all.
  constexpr int kInner = 80, kCycle = 8;
  std::vector<Eigen::Vector3d> scaled;  // exact_finish's rows
  std::vector<Eigen::Vector3d> seen;
  seen.reserve(kInner + 1);
  for (int outer = 0; outer < 60; ++outer) {
    seen.assign(1, u);
    for (int it = 0; it < kInner; ++it) {
      Eigen::Vector3d g;
      Eigen::Matrix3d H;
      rows.newton_system(u, t, s, g, H);
      const Eigen::Vector3d d = detail::newton_direction(H, g);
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
    if (Eigen::Vector3d ue; exact && exact_finish(A, amax, u, scaled, s, lambda, ue)) return ue;
    if (static_cast<double>(k) / t < gap) break;
    t *= 40.0;
  }
  lambda.resize(k);
  for (std::size_t i = 0; i < k; ++i) lambda[i] = 1.0 / (t * (1.0 - A[i].dot(u)));
  return u;
}

// Constraint generation's step: the most violated points (up to 8 of the 8 largest levels) join
// S, in index order on ties; returns how many joined. `order` holds the violated points (level
// above 1 - 1e-13). Every violated point's level is above every other one's, so the 8 largest of
// all are the 8 largest violated ones, or all of them and points that are not added: sorting the
// violated ones only is the same choice (a NaN level, which compares as no order, sorts all).
std::size_t add_most_violated(const std::vector<double>& lev, bool nan, std::vector<int>& order, std::vector<int>& S) {
  if (nan) {
    order.resize(lev.size());
    std::iota(order.begin(), order.end(), 0);
  }
  const std::size_t take = std::min<std::size_t>(8, order.size());
  std::partial_sort(order.begin(), order.begin() + static_cast<long>(take), order.end(),
                    [&](int a, int b) { return lev[a] > lev[b] || (lev[a] == lev[b] && a < b); });
  std::size_t added = 0;
  for (std::size_t c = 0; c < take; ++c)
    if (lev[order[c]] > 1.0 - 1e-13 && std::find(S.begin(), S.end(), order[c]) == S.end()) S.push_back(order[c]), ++added;
  return added;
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
  {  // the first index of each axis' largest power, in one pass
    int best[3] = {0, 0, 0};
    for (std::size_t i = 1; i < m; ++i)
      for (int j = 0; j < 3; ++j)
        if (W[i][j] > W[best[j]][j]) best[j] = static_cast<int>(i);
    for (int j = 0; j < 3; ++j) add(best[j]);
  }
  if (opt.start)
    for (int i : *opt.start)
      if (i >= 0 && static_cast<std::size_t>(i) < m) add(i);
  Eigen::Vector3d u;
  std::vector<double> lev(m);
  std::vector<int> order;
  order.reserve(m);
  for (int round = 0; round < 200; ++round) {
    std::vector<Eigen::Vector3d> A;
    A.reserve(S.size() + 3);
    for (int i : S) A.push_back(W[i]);
    for (int j = 0; j < 3; ++j) A.push_back(Eigen::Vector3d::Unit(j) / umax);
    std::vector<double> lam;
    u = barrier_solve(A, opt.gap, opt.exact, r.newton_steps, lam);
    double worst = 0.0;
    bool nan = false;
    order.clear();  // the violated points (level above 1 - 1e-13)
    for (std::size_t i = 0; i < m; ++i) {
      worst = std::max(worst, lev[i] = W[i].dot(u));
      if (lev[i] > 1.0 - 1e-13) order.push_back(static_cast<int>(i));
      nan = nan || std::isnan(lev[i]);
    }
    r.active = S;
    r.multipliers.assign(lam.begin(), lam.begin() + static_cast<long>(S.size()));
    if (worst <= 1.0 - 1e-13) break;
    if (add_most_violated(lev, nan, order, S) == 0) break;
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

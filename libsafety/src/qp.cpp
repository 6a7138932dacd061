#include "safety/qp.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fg {

const char* to_string(QpStatus s) {
  switch (s) {
    case QpStatus::optimal: return "optimal";
    case QpStatus::infeasible: return "infeasible";
    case QpStatus::max_iterations: return "max_iterations";
  }
  return "?";
}

void QpWorkspace::resize(int n_, int m_) {
  if (n_ == n && m_ <= m) return;
  n = n_;
  m = m_;
  Hinv.resize(n, n);
  L.resize(n, n);
  G.resize(n, n);
  M.resize(n, n);
  s.resize(m);
  z.resize(n);
  r.resize(n);
  w.resize(n);
  u.resize(n + 1);
  tmp.resize(n);
  Hn.resize(n);
  act.reserve(n + 1);
  in_act.resize(m);
}

namespace {

// In-place Cholesky of the leading k x k block of S into its lower triangle. False if not PD.
bool cholesky(Eigen::MatrixXd& S, int k) {
  for (int j = 0; j < k; ++j) {
    double d = S(j, j);
    for (int p = 0; p < j; ++p) d -= S(j, p) * S(j, p);
    if (!(d > 0.0)) return false;
    d = std::sqrt(d);
    S(j, j) = d;
    for (int i = j + 1; i < k; ++i) {
      double v = S(i, j);
      for (int p = 0; p < j; ++p) v -= S(i, p) * S(j, p);
      S(i, j) = v / d;
    }
  }
  return true;
}

// Solves (L L^T) x = rhs in place (x holds rhs on entry), L = lower triangle of S, size k.
void chol_solve(const Eigen::MatrixXd& S, int k, Eigen::VectorXd& x) {
  for (int i = 0; i < k; ++i) {
    double v = x[i];
    for (int p = 0; p < i; ++p) v -= S(i, p) * x[p];
    x[i] = v / S(i, i);
  }
  for (int i = k - 1; i >= 0; --i) {
    double v = x[i];
    for (int p = i + 1; p < k; ++p) v -= S(p, i) * x[p];
    x[i] = v / S(i, i);
  }
}

}  // namespace

namespace {

// Step 0: H^-1 (eq. 21 uses H = I) and the unconstrained minimiser x = -H^-1 f.
void unconstrained_start(const Eigen::MatrixXd& H, const Eigen::VectorXd& f, QpWorkspace& ws, QpResult& out,
                         const QpOptions& opt, int n) {
  if (opt.identity_hessian) {
    ws.Hinv.setIdentity();
  } else {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) ws.L(i, j) = H(i, j);
    if (!cholesky(ws.L, n)) throw std::invalid_argument("solve_qp: H is not positive definite");
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) ws.tmp[i] = (i == j) ? 1.0 : 0.0;
      chol_solve(ws.L, n, ws.tmp);
      for (int i = 0; i < n; ++i) ws.Hinv(i, j) = ws.tmp[i];
    }
  }
  Eigen::VectorXd& x = out.x;
  for (int i = 0; i < n; ++i) {
    double v = 0.0;
    for (int j = 0; j < n; ++j) v -= ws.Hinv(i, j) * f[j];
    x[i] = v;
  }
}

double row_slack(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, const Eigen::VectorXd& x, int i, int n) {
  double v = -b[i];
  for (int j = 0; j < n; ++j) v += A(i, j) * x[j];
  return v;
}

// Step 1: the most violated inactive row (scaled by its norm); -1 when x is feasible.
int most_violated_row(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, const Eigen::VectorXd& x,
                      const QpWorkspace& ws, const QpOptions& opt, int n, int m) {
  int p = -1;
  double worst = 0.0;
  for (int i = 0; i < m; ++i) {
    if (ws.in_act[i]) continue;
    const double si = row_slack(A, b, x, i, n);
    if (si >= -opt.feas_tol * (1.0 + std::abs(b[i]))) continue;
    double nrm = 0.0;
    for (int j = 0; j < n; ++j) nrm += A(i, j) * A(i, j);
    const double sc = si / std::sqrt(std::max(nrm, 1e-300));
    if (p < 0 || sc < worst) {
      p = i;
      worst = sc;
    }
  }
  return p;
}

// Step 2a: for row p against the q active rows, Hn = H^-1 n+, G = H^-1 N, M = N^T H^-1 N,
// w = N^T H^-1 n+, r = M^-1 w (the active multipliers' change), z = Hn - G r (the primal step,
// in the null space of the active rows), ztn = z . n+, nHn = n+^T H^-1 n+. False if M is not
// positive definite (cannot happen for independent active rows).
bool step_directions(const Eigen::MatrixXd& A, int p, QpWorkspace& ws, int n, int q, double& ztn, double& nHn) {
  for (int i = 0; i < n; ++i) {
    double v = 0.0;
    for (int j = 0; j < n; ++j) v += ws.Hinv(i, j) * A(p, j);
    ws.Hn[i] = v;
  }
  for (int k = 0; k < q; ++k) {
    const int c = ws.act[k];
    for (int i = 0; i < n; ++i) {
      double v = 0.0;
      for (int j = 0; j < n; ++j) v += ws.Hinv(i, j) * A(c, j);
      ws.G(i, k) = v;
    }
  }
  for (int k = 0; k < q; ++k) {
    for (int l = 0; l <= k; ++l) {
      double v = 0.0;
      for (int j = 0; j < n; ++j) v += A(ws.act[k], j) * ws.G(j, l);
      ws.M(k, l) = v;
      ws.M(l, k) = v;
    }
    double v = 0.0;
    for (int j = 0; j < n; ++j) v += ws.G(j, k) * A(p, j);
    ws.w[k] = v;
  }
  if (q > 0) {
    if (!cholesky(ws.M, q)) return false;
    for (int k = 0; k < q; ++k) ws.r[k] = ws.w[k];
    chol_solve(ws.M, q, ws.r);
  }
  ztn = nHn = 0.0;
  for (int i = 0; i < n; ++i) {
    double v = ws.Hn[i];
    for (int k = 0; k < q; ++k) v -= ws.G(i, k) * ws.r[k];
    ws.z[i] = v;
    ztn += v * A(p, i);
    nHn += ws.Hn[i] * A(p, i);
  }
  return true;
}

// Step 3: multipliers of the final active set, and the objective.
void finish(const Eigen::MatrixXd& H, const Eigen::VectorXd& f, const QpWorkspace& ws, QpResult& out,
            const QpOptions& opt, int n) {
  for (int k = 0; k < static_cast<int>(ws.act.size()); ++k)
    out.lambda[ws.act[k]] = std::max(0.0, ws.u[k]);
  out.active = static_cast<int>(ws.act.size());
  const Eigen::VectorXd& x = out.x;
  double obj = 0.0;
  for (int i = 0; i < n; ++i) {
    double hx = 0.0;
    if (opt.identity_hessian)
      hx = x[i];
    else
      for (int j = 0; j < n; ++j) hx += H(i, j) * x[j];
    obj += 0.5 * x[i] * hx + f[i] * x[i];
  }
  out.objective = obj;
}

// Step 2: adds row p to the active set (partial steps drop rows on the way). Returns optimal
// when p became active, else the run's final status (infeasible: Farkas certificate in out).
QpStatus add_row(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, int p, QpWorkspace& ws, QpResult& out,
                 const QpOptions& opt, int n) {
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::VectorXd& x = out.x;
  double uplus = 0.0;  // multiplier of the row being added
  while (true) {
    if (++out.iterations > opt.max_iterations) return QpStatus::max_iterations;
    const int q = static_cast<int>(ws.act.size());
    double ztn, nHn;
    if (!step_directions(A, p, ws, n, q, ztn, nHn)) return QpStatus::max_iterations;  // treated as a stall
    // Step 2b: partial (dual) step t1 limited by active multipliers, full step t2.
    double t1 = inf;
    int drop = -1;
    for (int k = 0; k < q; ++k) {
      if (ws.r[k] > 0.0) {
        const double tk = ws.u[k] / ws.r[k];
        if (tk < t1) {
          t1 = tk;
          drop = k;
        }
      }
    }
    const bool dependent = q >= n || !(ztn > opt.dep_tol * std::max(nHn, 1e-300)) || nHn <= 0.0;
    const double t2 = dependent ? inf : -row_slack(A, b, x, p, n) / ztn;
    if (t1 == inf && t2 == inf) {
      // n+ = N r with r <= 0: y_p = 1, y_act = -r is a Farkas certificate (see header).
      out.farkas[p] = 1.0;
      for (int k = 0; k < q; ++k) out.farkas[ws.act[k]] = std::max(0.0, -ws.r[k]);
      return QpStatus::infeasible;
    }
    const double t = std::min(t1, t2);
    if (!dependent)
      for (int i = 0; i < n; ++i) x[i] += t * ws.z[i];
    for (int k = 0; k < q; ++k) ws.u[k] -= t * ws.r[k];
    uplus += t;
    if (t2 <= t1) {  // full step: p becomes active
      ws.act.push_back(p);
      ws.u[q] = uplus;
      ws.in_act[p] = 1;
      return QpStatus::optimal;
    }
    // partial step: drop the row whose multiplier reached zero
    ws.in_act[ws.act[drop]] = 0;
    for (int k = drop; k + 1 < q; ++k) {
      ws.act[k] = ws.act[k + 1];
      ws.u[k] = ws.u[k + 1];
    }
    ws.act.pop_back();
  }
}

}  // namespace

void solve_qp(const Eigen::MatrixXd& H, const Eigen::VectorXd& f, const Eigen::MatrixXd& A,
              const Eigen::VectorXd& b, QpWorkspace& ws, QpResult& out, const QpOptions& opt) {
  const int n = static_cast<int>(f.size());
  const int m = static_cast<int>(b.size());
  if (n < 1 || (!opt.identity_hessian && (H.rows() != n || H.cols() != n)) ||
      (m > 0 && (A.rows() != m || A.cols() != n)))
    throw std::invalid_argument("solve_qp: inconsistent shapes (n = " + std::to_string(n) +
                                ", m = " + std::to_string(m) + ")");
  ws.resize(n, m);
  out.x.resize(n);
  out.lambda.resize(m);
  out.farkas.resize(m);
  out.lambda.setZero();
  out.farkas.setZero();
  out.iterations = 0;
  unconstrained_start(H, f, ws, out, opt, n);
  ws.act.clear();
  for (int i = 0; i < m; ++i) ws.in_act[i] = 0;
  while (true) {
    const int p = most_violated_row(A, b, out.x, ws, opt, n, m);
    if (p < 0) {
      out.status = QpStatus::optimal;
      break;
    }
    const QpStatus st = add_row(A, b, p, ws, out, opt, n);
    if (st != QpStatus::optimal) {
      out.status = st;
      break;
    }
  }
  finish(H, f, ws, out, opt, n);
}

QpResult solve_qp(const Eigen::MatrixXd& H, const Eigen::VectorXd& f, const Eigen::MatrixXd& A,
                  const Eigen::VectorXd& b, const QpOptions& opt) {
  QpWorkspace ws(static_cast<int>(f.size()), static_cast<int>(b.size()));
  QpResult r;
  solve_qp(H, f, A, b, ws, r, opt);
  return r;
}

}  // namespace fg

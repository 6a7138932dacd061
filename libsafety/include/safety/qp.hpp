// Small exact dense convex QP (the QP of eq. 21, and general n for tests):
//   minimise 1/2 x^T H x + f^T x   subject to   A x >= b   (row-wise)
// H: n x n symmetric positive definite; f: n; A: m x n; b: m. Bounds and force limits are
// ordinary rows (x_i >= lo  ->  e_i^T x >= lo;  x_i <= hi  ->  -e_i^T x >= -hi).
// Method: Goldfarb-Idnani dual active set (Math. Prog. 27, 1983). It starts at the
// unconstrained minimum -H^-1 f and adds the most violated constraint until all hold, dropping
// constraints whose multiplier would turn negative. The active-set projections are recomputed
// from H^-1 at each step (exact for the small sizes used here: n <= 8, m <= ~64).
// No allocation after the workspace was sized for (n, m): reuse one QpWorkspace per problem size.
// Guarantees on `optimal`: A x >= b - feas_tol*(1+|b|), lambda >= 0, complementarity and
// stationarity H x + f = A^T lambda up to rounding. On `infeasible`: `farkas` holds y >= 0 with
// A^T y ~= 0 and b^T y > 0, a certificate that no x satisfies A x >= b.
#pragma once
#include <Eigen/Core>
#include <vector>

namespace fg {

enum class QpStatus { optimal, infeasible, max_iterations };
const char* to_string(QpStatus s);

struct QpOptions {
  double feas_tol = 1e-10;     // a row counts as violated when a_i x - b_i < -feas_tol*(1+|b_i|)
  double dep_tol = 1e-12;      // n+ linearly dependent on the active rows when z^T n+ <= dep_tol n+^T H^-1 n+
  int max_iterations = 200;    // additions + drops
  bool identity_hessian = false;  // H = I (the filter's eq. 21): skips the factorisation
};

struct QpResult {
  QpStatus status = QpStatus::max_iterations;
  Eigen::VectorXd x;        // n: minimiser (on infeasible: the last dual iterate)
  Eigen::VectorXd lambda;   // m: multipliers, >= 0, zero off the active set
  Eigen::VectorXd farkas;   // m: infeasibility certificate (only on infeasible)
  double objective = 0.0;   // 1/2 x^T H x + f^T x
  int iterations = 0;
  int active = 0;           // size of the final active set
};

// Scratch space sized for n variables and at most m rows. Reuse it: solve_qp only writes into it.
struct QpWorkspace {
  QpWorkspace() = default;
  QpWorkspace(int n, int m) { resize(n, m); }
  void resize(int n, int m);
  int n = 0, m = 0;
  Eigen::MatrixXd Hinv, G, M, L;
  Eigen::VectorXd s, z, r, w, u, tmp, Hn;
  std::vector<int> act;      // active row indices (size <= n)
  std::vector<char> in_act;  // m flags
};

// Solves the QP. Shapes: H n x n, f n, A m x n, b m (throws std::invalid_argument otherwise,
// or when H is not positive definite). `ws` is resized when needed (allocates only then);
// `out`'s vectors are resized to n / m (no allocation when already that size).
void solve_qp(const Eigen::MatrixXd& H, const Eigen::VectorXd& f, const Eigen::MatrixXd& A,
              const Eigen::VectorXd& b, QpWorkspace& ws, QpResult& out, const QpOptions& opt = {});

// Convenience form that allocates its own workspace.
QpResult solve_qp(const Eigen::MatrixXd& H, const Eigen::VectorXd& f, const Eigen::MatrixXd& A,
                  const Eigen::VectorXd& b, const QpOptions& opt = {});

}  // namespace fg

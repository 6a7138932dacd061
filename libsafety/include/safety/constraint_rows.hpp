// Linear rows a . F >= b on the filter's decision, the Cartesian force F on the tool tip (N,
// base frame), with a tag saying what each row keeps: the rows that whole_body_rows.hpp and
// joint_limit_rows.hpp add to the QP of eq. 21 next to the tip's barrier rows.
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

namespace fg {

enum class RowKind { body, q_lower, q_upper, dq, tau, dtau, ddq, jerk };
const char* to_string(RowKind k);

struct ConstraintRows {
  std::vector<Eigen::Vector3d> a;  // row normals (units depend on the kind; the filter scales each to |a| = 1)
  std::vector<double> b;
  std::vector<RowKind> kind;
  std::vector<int> index;  // body pair index (body) or joint 0..6
  void reserve(std::size_t n) {
    a.reserve(n);
    b.reserve(n);
    kind.reserve(n);
    index.reserve(n);
  }
  void clear() {
    a.clear();
    b.clear();
    kind.clear();
    index.clear();
  }
  std::size_t size() const { return a.size(); }
  void add(const Eigen::Vector3d& ai, double bi, RowKind k, int i) {
    a.push_back(ai);
    b.push_back(bi);
    kind.push_back(k);
    index.push_back(i);
  }
};

}  // namespace fg

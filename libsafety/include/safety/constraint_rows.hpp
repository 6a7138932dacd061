// Linear rows a . tau >= b on the Franka filter's decision, the joint torque tau (N m, 7) held
// over the coming period, with a tag saying what each row keeps: the tip's barrier rows (eq.
// 21), the speed row, the whole-body rows (whole_body_rows.hpp) and the joint-limit rows
// (joint_limit_rows.hpp) of one QP.
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

namespace fg {

enum class RowKind { tip, speed, body, q_lower, q_upper, dq, tau, dtau, ddq, jerk };
const char* to_string(RowKind k);

struct ConstraintRows {
  using Row = Eigen::Matrix<double, 7, 1>;
  std::vector<Row> a;  // row normals (units depend on the kind; the filter scales each to |a| = 1)
  std::vector<double> b;
  std::vector<RowKind> kind;
  std::vector<int> index;  // super-ellipsoid (tip), body pair (body) or joint 0..6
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
  void add(const Row& ai, double bi, RowKind k, int i) {
    a.push_back(ai);
    b.push_back(bi);
    kind.push_back(k);
    index.push_back(i);
  }
};

}  // namespace fg

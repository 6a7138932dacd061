// The one builder of HOCBF rows (eq. 21) on a QP's decision u, with the sampled-data margin and
// its memory between control steps.
//
// A row is psi2(u) = psi2_free + a . u >= margin, returned as a . u >= rhs = margin - psi2_free.
// The decision u is held over the control period (zero-order hold), so the continuous-time
// condition psi2 >= 0 must hold over the whole period, not only at its start (barrier.hpp). The
// margin of row `id` at step k estimates the change of psi2 over one period from the last one:
//   margin_k = margin_floor + margin_gain * |psi2_k(u_{k-1}) - psi2_{k-1}(u_{k-1})|,
// psi2_k(u_{k-1}) = psi2_free + a . u_{k-1} at this step's state, psi2_{k-1}(u_{k-1}) the value the
// row had when u_{k-1} was chosen. A row that was not built at the previous step (first step, or
// culled then) gets margin_floor alone.
// N: the decision's dimension (3: the tip force, N; 7: the Franka's joint torque, N m).
#pragma once
#include <Eigen/Core>
#include <vector>

namespace fg {

template <int N>
class BarrierRowBuilder {
 public:
  using Decision = Eigen::Matrix<double, N, 1>;

  // rows: how many row ids (0..rows-1); margin_floor, margin_gain >= 0 (units of psi2; 1).
  BarrierRowBuilder(int rows, double margin_floor, double margin_gain);

  // Starts a control step: the rows built since the last begin_step become the previous ones.
  void begin_step();
  // The right-hand side of row `id` at this step (margin - psi2_free), remembering psi2_free and a
  // for commit(). Called at most once per id and step.
  double rhs(int id, double psi2_free, const Decision& a);
  // After the QP: u is the decision applied over this period; records psi2(u) of every row built.
  void commit(const Decision& u);
  // Whether row `id` was built at the previous step.
  bool was_built(int id) const { return was_built_[id] != 0; }

 private:
  double floor_, gain_;
  std::vector<char> built_, was_built_;
  std::vector<int> built_ids_, was_built_ids_;
  std::vector<double> psi2_free_, prev_psi2_;
  std::vector<Decision> a_;
  Decision u_prev_ = Decision::Zero();
};

extern template class BarrierRowBuilder<3>;
extern template class BarrierRowBuilder<7>;

}  // namespace fg

#include "safety/barrier_row_builder.hpp"

#include <cmath>
#include <stdexcept>

namespace fg {

template <int N>
BarrierRowBuilder<N>::BarrierRowBuilder(int rows, double margin_floor, double margin_gain)
    : floor_(margin_floor),
      gain_(margin_gain),
      built_(static_cast<std::size_t>(rows), 0),
      was_built_(static_cast<std::size_t>(rows), 0),
      psi2_free_(static_cast<std::size_t>(rows), 0.0),
      prev_psi2_(static_cast<std::size_t>(rows), 0.0),
      a_(static_cast<std::size_t>(rows), Decision::Zero()) {
  if (rows < 0 || !(margin_floor >= 0.0) || !(margin_gain >= 0.0))
    throw std::invalid_argument("BarrierRowBuilder: rows >= 0, margin floor and gain >= 0");
  built_ids_.reserve(static_cast<std::size_t>(rows));
  was_built_ids_.reserve(static_cast<std::size_t>(rows));
}

template <int N>
void BarrierRowBuilder<N>::begin_step() {
  for (const int id : was_built_ids_) was_built_[id] = 0;
  std::swap(built_, was_built_);
  std::swap(built_ids_, was_built_ids_);
  built_ids_.clear();
}

template <int N>
double BarrierRowBuilder<N>::rhs(int id, double psi2_free, const Decision& a) {
  double margin = floor_;
  if (was_built_[id]) margin += gain_ * std::abs(psi2_free + a.dot(u_prev_) - prev_psi2_[id]);
  built_[id] = 1;
  built_ids_.push_back(id);
  psi2_free_[id] = psi2_free;
  a_[id] = a;
  return margin - psi2_free;
}

template <int N>
void BarrierRowBuilder<N>::commit(const Decision& u) {
  for (const int id : built_ids_) prev_psi2_[id] = psi2_free_[id] + a_[id].dot(u);
  u_prev_ = u;
}

template class BarrierRowBuilder<3>;
template class BarrierRowBuilder<7>;

}  // namespace fg

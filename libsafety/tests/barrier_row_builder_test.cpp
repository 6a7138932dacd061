#include "safety/barrier_row_builder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace {

// The margin by hand: floor + gain |psi2_k(u_{k-1}) - psi2_{k-1}(u_{k-1})| for a row built at the
// step before, floor alone otherwise; rhs = margin - psi2_free.
TEST(BarrierRowBuilder, MarginIsTheChangeOfPsi2UnderTheHeldDecision) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> N;
  const double floor = 0.2, gain = 2.0;
  fg::BarrierRowBuilder<7> b(3, floor, gain);
  using D = fg::BarrierRowBuilder<7>::Decision;
  auto rnd = [&] {
    D v;
    for (int i = 0; i < 7; ++i) v[i] = N(rng);
    return v;
  };
  double prev_psi2[3] = {0, 0, 0};
  bool prev_built[3] = {false, false, false};
  D u_prev = D::Zero();
  for (int step = 0; step < 50; ++step) {
    b.begin_step();
    bool built[3];
    double psi2_free[3];
    D a[3];
    for (int id = 0; id < 3; ++id) {
      built[id] = (step + id) % 4 != 0;  // rows culled now and then
      EXPECT_EQ(b.was_built(id), prev_built[id]);
      if (!built[id]) continue;
      psi2_free[id] = N(rng);
      a[id] = rnd();
      const double margin =
          floor + (prev_built[id] ? gain * std::abs(psi2_free[id] + a[id].dot(u_prev) - prev_psi2[id]) : 0.0);
      EXPECT_DOUBLE_EQ(b.rhs(id, psi2_free[id], a[id]), margin - psi2_free[id]) << step << " " << id;
    }
    const D u = rnd();
    b.commit(u);
    for (int id = 0; id < 3; ++id) {
      prev_built[id] = built[id];
      if (built[id]) prev_psi2[id] = psi2_free[id] + a[id].dot(u);
    }
    u_prev = u;
  }
}

TEST(BarrierRowBuilder, RefusesNegativeMargins) {
  EXPECT_THROW(fg::BarrierRowBuilder<3>(2, -1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(fg::BarrierRowBuilder<3>(2, 0.0, std::nan("")), std::invalid_argument);
}

}  // namespace

// Cost of the simulated Franka per 1 kHz control step (the real robot's loop gives 1 ms).
//   FrankaStateUpdate: FK, 6x7 J, dJ dq, M, C dq, g (update_franka_state, full)
//   FrankaStateUpdateKdl: the same from KDL's solvers (update_franka_state_kdl, the tests' oracle)
//   FrankaModelUpdate: the above + controller terms, B = J_p M^-1 J_p^T and drift
//                      (FrankaRobot::set_state; includes one extra FK + J)
//   FrankaForwardDynamics: one RK4 stage (articulated-body algorithm)
//   FrankaRobotStep: a whole step(F, 1 ms): torque map, RK4 (3 new stages), model update
// Run: build-robot/bin/franka_bench --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "safety/franka_robot.hpp"
#include "safety/franka_state.hpp"

namespace {

fg::Vector7d test_q() {
  fg::Vector7d q;
  q << 0.1, -0.6, 0.2, -2.2, 0.1, 1.7, 0.9;
  return q;
}

void FrankaStateUpdate(benchmark::State& st) {
  const fg::FrankaModel m = fg::make_franka_model();
  fg::FrankaState s(m);
  const fg::Vector7d q = test_q(), dq = fg::Vector7d::Constant(0.2);
  for (auto _ : st) {
    fg::update_franka_state(m, q, dq, s);
    benchmark::DoNotOptimize(s.M.data());
  }
}
BENCHMARK(FrankaStateUpdate);

void FrankaStateUpdateKdl(benchmark::State& st) {
  const fg::FrankaModel m = fg::make_franka_model();
  fg::FrankaState s(m);
  const fg::Vector7d q = test_q(), dq = fg::Vector7d::Constant(0.2);
  for (auto _ : st) {
    fg::update_franka_state_kdl(m, q, dq, s);
    benchmark::DoNotOptimize(s.M.data());
  }
}
BENCHMARK(FrankaStateUpdateKdl);

void FrankaModelUpdate(benchmark::State& st) {
  fg::FrankaRobot r;
  const fg::Vector7d q = test_q(), dq = fg::Vector7d::Constant(0.2);
  for (auto _ : st) {
    r.set_state(q, dq);
    benchmark::DoNotOptimize(r.tip().drift.data());
  }
}
BENCHMARK(FrankaModelUpdate);

void FrankaForwardDynamics(benchmark::State& st) {
  const fg::FrankaModel m = fg::make_franka_model();
  fg::FrankaState s(m);
  const fg::Vector7d q = test_q(), dq = fg::Vector7d::Constant(0.2), tau = fg::Vector7d::Constant(1.0);
  for (auto _ : st) {
    fg::Vector7d a = fg::franka_forward_dynamics(m, q, dq, tau, s);
    benchmark::DoNotOptimize(a.data());
  }
}
BENCHMARK(FrankaForwardDynamics);

void FrankaRobotStep(benchmark::State& st) {
  fg::FrankaRobot r;
  r.reset(Eigen::Vector3d(0.5, 0.1, 0.3));
  const Eigen::Vector3d hold = r.tip().position;
  for (auto _ : st) {
    const fg::TipState& t = r.tip();
    r.step(400.0 * (hold - t.position) - 40.0 * t.velocity, 1e-3);
    benchmark::DoNotOptimize(r.tip().position.data());
  }
}
BENCHMARK(FrankaRobotStep);

}  // namespace

BENCHMARK_MAIN();

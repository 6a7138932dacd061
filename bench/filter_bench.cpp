// One control step of the safety filter: model update (point robot, and the Franka when built),
// 12 barrier rows (barrier.hpp), the QP of eq. 21 (qp.hpp). Reports the step time and its ratio
// to the Franka's 1 ms control period (counter "of_1ms_period"). Not a test.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <random>

#include "safety/barrier.hpp"
#include "safety/nominal.hpp"
#include "safety/point_robot.hpp"
#include "safety/qp.hpp"
#if __has_include("safety/franka_robot.hpp")
#include "safety/franka_robot.hpp"
#define FG_HAVE_FRANKA 1
#endif

namespace {

std::vector<fg::SuperEllipsoid> twelve() {
  std::mt19937_64 g(42);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<fg::SuperEllipsoid> env;
  for (int i = 0; i < 12; ++i) {
    fg::SuperEllipsoid se;
    se.center = Eigen::Vector3d(0.4 + 0.2 * U(g), -0.2 + 0.4 * U(g), 0.2 + 0.2 * U(g));
    se.semi_axes = Eigen::Vector3d(0.02 + 0.02 * U(g), 0.01 + 0.02 * U(g), 0.004);
    se.exponent = 1.0 + 2.0 * U(g);
    se.rotation = Eigen::Quaterniond(U(g) - 0.5, U(g) - 0.5, U(g) - 0.5, U(g) - 0.5).normalized().toRotationMatrix();
    env.push_back(se);
  }
  return env;
}

void control_step(benchmark::State& state, fg::Robot& robot) {
  const auto env = twelve();
  const int nb = static_cast<int>(env.size());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(nb + 6, 3);
  Eigen::VectorXd b(nb + 6), f(3);
  for (int j = 0; j < 3; ++j) {
    A(nb + j, j) = 1.0;
    A(nb + 3 + j, j) = -1.0;
    b[nb + j] = b[nb + 3 + j] = -100.0;
  }
  fg::QpWorkspace ws(3, nb + 6);
  fg::QpResult qr;
  fg::QpOptions qo;
  qo.identity_hessian = true;
  const Eigen::Vector3d start(0.5, 0.0, 0.45), goal(0.5, 0.0, 0.15);
  robot.reset(start);
  long k = 0;
  for (auto _ : state) {
    const double u = static_cast<double>(k % 2000) / 2000.0;
    const Eigen::Vector3d pr = start + u * (goal - start);
    const fg::TipState& tip = robot.tip();
    const Eigen::Vector3d Fn = fg::nominal_force(pr, (goal - start) / 2.0, tip.position, tip.velocity);
    for (int i = 0; i < nb; ++i) {
      const fg::BarrierRow row = fg::barrier_row(env[i], tip, 0.0);
      const double na = row.a.norm();
      A.row(i) = row.a.transpose() / na;
      b[i] = row.rhs / na;
    }
    f = -Fn;
    fg::solve_qp(Eigen::MatrixXd(), f, A, b, ws, qr, qo);
    robot.step(qr.x, 1e-3);  // model update for the next step
    benchmark::DoNotOptimize(qr.x.data());
    if (++k % 2000 == 0) robot.reset(start);
  }
  state.counters["of_1ms_period"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 1e-3,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_StepPointRobot(benchmark::State& state) {
  fg::PointRobot r;
  control_step(state, r);
}
BENCHMARK(BM_StepPointRobot)->Repetitions(5)->ReportAggregatesOnly(true);

#ifdef FG_HAVE_FRANKA
void BM_StepFranka(benchmark::State& state) {
  fg::FrankaRobot r;
  control_step(state, r);
}
BENCHMARK(BM_StepFranka)->Repetitions(5)->ReportAggregatesOnly(true);
#endif

void BM_QpOnly12Barriers(benchmark::State& state) {
  // A step where several barriers are active at once: worst-case-ish QP.
  std::mt19937_64 g(7);
  std::normal_distribution<double> N(0.0, 1.0);
  Eigen::MatrixXd A(18, 3);
  Eigen::VectorXd b(18), f(3);
  for (int i = 0; i < 12; ++i) {
    A.row(i) = Eigen::Vector3d(N(g), N(g), N(g)).normalized().transpose();
    b[i] = 5.0 * N(g);
  }
  for (int j = 0; j < 3; ++j) {
    A.row(12 + j) = Eigen::RowVector3d::Unit(j);
    A.row(15 + j) = -Eigen::RowVector3d::Unit(j);
    b[12 + j] = b[15 + j] = -100.0;
  }
  f << 30, -20, 10;
  fg::QpWorkspace ws(3, 18);
  fg::QpResult r;
  fg::QpOptions o;
  o.identity_hessian = true;
  for (auto _ : state) {
    fg::solve_qp(Eigen::MatrixXd(), f, A, b, ws, r, o);
    benchmark::DoNotOptimize(r.x.data());
  }
  state.counters["active"] = r.active;
}
BENCHMARK(BM_QpOnly12Barriers);

}  // namespace

BENCHMARK_MAIN();

// One control step of the safety filter: model update (point robot and Franka),
// 12 barrier rows (barrier.hpp), the QP of eq. 21 (qp.hpp). Reports the step time and its ratio
// to the Franka's 1 ms control period (counter "of_1ms_period"). Not a test.
// BM_FilterFranka*: whole runs of run_filter on a paper-like scene (three plates of two
// super-ellipsoids, 10 s reference), side by side: the torque QP with whole-body and joint-limit
// rows, with joint limits only, and with the tip rows only; counters = medians over the run's
// steps of the QP step (rows + solve: qp_med_us) and of the whole step (model update, rows,
// solve, the samples' whole-body check: step_med_us).
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>

#include "safety/barrier.hpp"
#include "safety/filter.hpp"
#include "safety/nominal.hpp"
#include "safety/point_robot.hpp"
#include "safety/qp.hpp"
#include "safety/franka_robot.hpp"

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

void BM_StepFranka(benchmark::State& state) {
  fg::FrankaRobot r;
  control_step(state, r);
}
BENCHMARK(BM_StepFranka)->Repetitions(5)->ReportAggregatesOnly(true);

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

std::vector<fg::SuperEllipsoid> paper_like() {
  std::vector<fg::SuperEllipsoid> env;
  for (double y : {-0.1776, 0.0224, 0.1224})
    for (double x : {0.5567, 0.4836}) {
      fg::SuperEllipsoid se;
      se.center = Eigen::Vector3d(x, y, 0.28);
      se.rotation = Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();  // thin axis along y
      se.semi_axes = Eigen::Vector3d(0.046, 0.068, 0.0027);
      se.exponent = 4.0;
      env.push_back(se);
    }
  return env;
}

fg::Reference paper_like_reference() {
  const Eigen::Vector3d w[] = {{0.55, 0.2, 0.28}, {0.57, 0.07, 0.28}, {0.48, -0.08, 0.28},
                               {0.47, -0.24, 0.28}, {0.5, -0.27, 0.28}, {0.5, -0.3, 0.28}};
  double total = 0.0;
  for (int i = 0; i < 5; ++i) total += (w[i + 1] - w[i]).norm();
  fg::Reference r;
  for (int k = 0; k <= 1000; ++k) {  // 10 s at 100 Hz, min-jerk along the polyline
    const double u = k / 1000.0, s = total * u * u * u * (10 - 15 * u + 6 * u * u);
    double acc = 0.0;
    int i = 0;
    while (i < 4 && acc + (w[i + 1] - w[i]).norm() < s) acc += (w[i + 1] - w[i]).norm(), ++i;
    const Eigen::Vector3d p = w[i] + (w[i + 1] - w[i]).normalized() * std::min(s - acc, (w[i + 1] - w[i]).norm());
    r.t.push_back(k / 100.0);
    r.x.push_back(p.x());
    r.y.push_back(p.y());
    r.z.push_back(p.z());
  }
  return r;
}

double median_us(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return 1e6 * v[v.size() / 2];
}

void filter_run(benchmark::State& state, bool whole_body, bool joint_limits) {
  const auto env = paper_like();
  const fg::Reference ref = paper_like_reference();
  fg::FilterOptions opt;
  opt.speed_limit = 0.3;
  opt.whole_body.enabled = whole_body;
  opt.joint_limits.enabled = joint_limits;
  double qp = 0.0, step = 0.0, control = 0.0, rt_cpu = 0.0, rt_run = 0.0;
  long infeasible = 0;
  for (auto _ : state) {
    fg::FrankaRobotOptions ro;
    ro.gain_ramp_time = 0.5;
    fg::FrankaRobot robot(ro);
    const fg::FilterResult r = fg::run_filter(env, ref, "bench", robot, opt);
    qp = median_us(r.qp_seconds);
    step = median_us(r.step_seconds);
    control = median_us(r.control_seconds);
    rt_cpu = r.loop_cpu_seconds > 0.0 ? static_cast<double>(r.samples.size() - 1) / opt.rate / r.loop_cpu_seconds : 0.0;
    rt_run = r.run_wall_seconds > 0.0 ? static_cast<double>(r.samples.size() - 1) / opt.rate / r.run_wall_seconds : 0.0;
    infeasible = r.infeasible_steps;
  }
  state.counters["control_med_us"] = control;  // the step less the simulated plant's integration
  state.counters["realtime_cpu"] = rt_cpu;     // simulated time / the loop's thread CPU time
  state.counters["realtime_run"] = rt_run;     // simulated time / wall time of loop + verification thread
  state.counters["qp_med_us"] = qp;
  state.counters["step_med_us"] = step;
  state.counters["infeasible"] = static_cast<double>(infeasible);
}

void BM_FilterFrankaWholeBodyAndLimits(benchmark::State& s) { filter_run(s, true, true); }
void BM_FilterFrankaLimitsOnly(benchmark::State& s) { filter_run(s, false, true); }
void BM_FilterFrankaTipOnly(benchmark::State& s) { filter_run(s, false, false); }
BENCHMARK(BM_FilterFrankaWholeBodyAndLimits)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_FilterFrankaLimitsOnly)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_FilterFrankaTipOnly)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();

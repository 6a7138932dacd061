#include "safety/joint_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fg {

namespace {
void check(const FilterResult& r) {
  if (r.samples.size() < 2 || r.samples.front().q.size() != 7)
    throw std::invalid_argument("joint trajectory: the run has no joint state (a Franka run)");
  const double dt = r.samples[1].t - r.samples[0].t;
  if (std::abs(dt - 1e-3) > 1e-9)
    throw std::invalid_argument("joint trajectory: needs the 1 kHz control rate, got a period of " +
                                std::to_string(dt) + " s");
}
}  // namespace

Table joint_trajectory_table(const FilterResult& r) {
  check(r);
  Table t;
  t.comments = {"fghocbf joint trajectory: libfranka motion generator input, one row per 1 ms (docs/replay.md)",
                "q: rad, dq: rad/s; row 0 is the start at rest"};
  t.columns = {"t"};
  for (const char* pre : {"q", "dq"})
    for (int j = 1; j <= 7; ++j) t.columns.push_back(pre + std::to_string(j));
  t.rows.reserve(r.samples.size());
  for (const FilterSample& s : r.samples) {
    std::vector<double> row{s.t};
    for (int j = 0; j < 7; ++j) row.push_back(s.q[j]);
    for (int j = 0; j < 7; ++j) row.push_back(s.dq[j]);
    t.rows.push_back(std::move(row));
  }
  return t;
}

JointTrajectoryRatios joint_trajectory_ratios(const FilterResult& r) {
  check(r);
  const double eps = 1e-3, dt = 1e-3;  // rate_limiting.h: kLimitEps, kDeltaT
  const double jerk[7] = {7500, 3750, 5000, 6250, 7500, 10000, 10000}, acc[7] = {15, 7.5, 10, 12.5, 15, 20, 20};
  const double vel[7] = {2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61};
  JointTrajectoryRatios out;
  for (int j = 0; j < 7; ++j) {
    const double jm = jerk[j] - eps, am = acc[j] - eps, vm = vel[j] - eps - 3.0 * dt * am;
    const double mid = 0.5 * (r.q_max[j] + r.q_min[j]), half = 0.5 * (r.q_max[j] - r.q_min[j]);
    double v_prev = 0.0, a_prev = 0.0;
    for (std::size_t k = 0; k < r.samples.size(); ++k) {
      const double q = r.samples[k].q[j];
      out.q = std::max(out.q, std::abs(q - mid) / half);
      if (k == 0) continue;
      const double v = (q - r.samples[k - 1].q[j]) / dt, a = (v - v_prev) / dt, jk = (a - a_prev) / dt;
      out.dq = std::max(out.dq, std::abs(v) / vm);
      out.ddq = std::max(out.ddq, std::abs(a) / am);
      out.jerk = std::max(out.jerk, std::abs(jk) / jm);
      v_prev = v;
      a_prev = a;
    }
  }
  return out;
}

}  // namespace fg

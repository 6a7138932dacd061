// Safety as a property: hundreds of seeded random scenes (random super-ellipsoids with n in
// [1, 3], straight references driven through them), point robot (and the Franka on a subset):
// HOCBF and FG-HOCBF never let sigma go below zero at any sample, nor between samples (cubic
// Hermite resampling inside the filter, and an independent exact re-simulation of the held
// forces for the point robot), unless the filter reported infeasible steps (counted, explained).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "safety/filter.hpp"
#include "safety/point_robot.hpp"
#include "safety/random_scene.hpp"
#include "safety/franka_robot.hpp"

namespace {

double exact_between(const std::vector<fg::SuperEllipsoid>& env, const fg::FilterResult& r, double dt) {
  // Constant acceleration F/m over each period: sample 20 points exactly (mass 1).
  double m = 1e9;
  for (std::size_t k = 0; k + 1 < r.samples.size(); ++k) {
    const auto& s = r.samples[k];
    for (int j = 1; j <= 20; ++j) {
      const double u = dt * j / 20.0;
      const Eigen::Vector3d p = s.p + s.v * u + 0.5 * s.force * u * u;
      for (const auto& se : env) m = std::min(m, se.sigma(p));
    }
  }
  return m;
}

struct Tally {
  int runs = 0, unsafe = 0, infeasible_runs = 0, infeasible_and_unsafe = 0, rejected = 0;
  double worst = 1e9;
};

void run_scenes(const char* label, fg::FilterMethod method, int count, bool franka, Tally& tally) {
  for (int seed = 1; seed <= count; ++seed) {
    const fg::RandomScene sc = fg::random_scene(static_cast<std::uint64_t>(seed) * 7919u);
    std::unique_ptr<fg::Robot> robot;
    if (franka) robot = std::make_unique<fg::FrankaRobot>();
    if (!robot) robot = std::make_unique<fg::PointRobot>();
    fg::FilterOptions opt;
    opt.method = method;
    opt.check_substeps = 8;
    fg::FilterResult r;
    try {
      r = fg::run_filter(sc.envelope, sc.reference, "scene", *robot, opt);
    } catch (const std::exception& e) {
      // The Franka's whole-body check rejects a scene whose super-ellipsoid already holds a link
      // at the start (exit 2 in fg-filter): invalid input for the whole body, not a failure.
      if (franka && std::string(e.what()).find("start pose has") != std::string::npos) {
        ++tally.rejected;
        continue;
      }
      ADD_FAILURE() << label << " seed " << seed << ": " << e.what();
      continue;
    }
    double hmin = 1e9;
    for (const auto& s : r.samples) hmin = std::min({hmin, s.h_min, s.h_min_between});
    if (!franka) hmin = std::min(hmin, exact_between(sc.envelope, r, 1.0 / opt.rate));
    ++tally.runs;
    tally.worst = std::min(tally.worst, hmin);
    if (r.infeasible_steps > 0) ++tally.infeasible_runs;
    if (hmin < 0.0) {
      ++tally.unsafe;
      if (r.infeasible_steps > 0) {
        ++tally.infeasible_and_unsafe;
        std::printf("%s seed %d: min sigma %.3g after %ld infeasible steps: %s\n", label, seed, hmin,
                    r.infeasible_steps, r.infeasible_reasons.empty() ? "" : r.infeasible_reasons[0].c_str());
      } else {
        ADD_FAILURE() << label << " seed " << seed << ": sigma " << hmin << " < 0 without an infeasible step";
      }
    }
  }
  std::printf(
      "%s: %d runs, worst sigma %.4g, runs with infeasible steps %d, unsafe %d (all reported infeasible: "
      "%d)\n",
      label, tally.runs, tally.worst, tally.infeasible_runs, tally.unsafe, tally.infeasible_and_unsafe);
}

TEST(SafetyProperty, PointRobotHocbf) {
  Tally t;
  run_scenes("point hocbf", fg::FilterMethod::hocbf, 300, false, t);
  EXPECT_LE(t.infeasible_runs, t.runs / 20);  // must be rare
}

TEST(SafetyProperty, PointRobotFgHocbf) {
  Tally t;
  run_scenes("point fg-hocbf", fg::FilterMethod::fg_hocbf, 300, false, t);
  EXPECT_LE(t.infeasible_runs, t.runs / 20);
}

TEST(SafetyProperty, FrankaSubset) {
  Tally t;
  run_scenes("franka fg-hocbf", fg::FilterMethod::fg_hocbf, 10, true, t);
  run_scenes("franka hocbf", fg::FilterMethod::hocbf, 10, true, t);
  EXPECT_LE(t.infeasible_runs, t.runs / 5);
  EXPECT_LE(t.rejected, 4);  // start poses with a link inside (seed 8: link7b)
  std::printf("franka: %d scenes rejected (a body inside at the start)\n", t.rejected);
}

}  // namespace

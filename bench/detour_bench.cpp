// The guidance study (a measurement, not a test): the detour (max over t of |p - p_ref|) of
// HOCBF and FG-HOCBF on the same 200 seeded random scenes (random_scene.hpp), point robot.
//   detour_bench            mean / median / p90 detour per variant of the paper guidance's rules
//                           (sign and end of F_a, eta_b, rim stiffness, hold-pd: guidance.hpp)
//   detour_bench per-scene  one line per scene: HOCBF's and FG-HOCBF's (default options) detour,
//                           when it peaks, the final distance, and each guidance event
// Build and run: cmake --build build --target detour_bench && build/bin/detour_bench
// (docs/guidance.md "Sign and end rules").
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <vector>

#include "safety/filter.hpp"
#include "safety/point_robot.hpp"
#include "safety/random_scene.hpp"

namespace {

void variants() {
  struct Variant {
    const char* name;
    fg::FilterMethod method;
    fg::GuidanceSign sign;
    fg::GuidanceEnd end;
    double rim_stiffness = 0.0, eta_b = 40.0;
    bool hold_pd = false;
  };
  const Variant variants[] = {
      {"hocbf", fg::FilterMethod::hocbf, fg::GuidanceSign::surface_rim, fg::GuidanceEnd::passed},
      {"fg-hocbf surface-rim passed b40", fg::FilterMethod::fg_hocbf, fg::GuidanceSign::surface_rim,
       fg::GuidanceEnd::passed},
      {"fg-hocbf surface-rim beside-rim b40", fg::FilterMethod::fg_hocbf, fg::GuidanceSign::surface_rim,
       fg::GuidanceEnd::beside_rim},
      {"fg-hocbf element entered-left b40", fg::FilterMethod::fg_hocbf, fg::GuidanceSign::element,
       fg::GuidanceEnd::entered_left},
      {"fg-hocbf velocity passed b40", fg::FilterMethod::fg_hocbf, fg::GuidanceSign::velocity,
       fg::GuidanceEnd::passed},
      {"fg-hocbf surface-rim passed rimK b40", fg::FilterMethod::fg_hocbf, fg::GuidanceSign::surface_rim,
       fg::GuidanceEnd::passed, 400.0},
      {"fg-hocbf surface-rim passed rimK b10", fg::FilterMethod::fg_hocbf, fg::GuidanceSign::surface_rim,
       fg::GuidanceEnd::passed, 400.0, 10.0},
      {"fg-hocbf surface-rim passed b10", fg::FilterMethod::fg_hocbf,
       fg::GuidanceSign::surface_rim, fg::GuidanceEnd::passed, 0.0, 10.0},
      {"fg-hocbf surface-rim cleared b10", fg::FilterMethod::fg_hocbf, fg::GuidanceSign::surface_rim,
       fg::GuidanceEnd::cleared, 0.0, 10.0},
      {"fg-hocbf score passed b10", fg::FilterMethod::fg_hocbf, fg::GuidanceSign::score,
       fg::GuidanceEnd::passed, 0.0, 10.0},
      {"fg-hocbf score passed rimK b10", fg::FilterMethod::fg_hocbf, fg::GuidanceSign::score,
       fg::GuidanceEnd::passed, 400.0, 10.0},
      {"fg-hocbf defaults (score, cleared, b10)", fg::FilterMethod::fg_hocbf, fg::GuidanceSign::score,
       fg::GuidanceEnd::cleared, 0.0, 10.0},
      {"fg-hocbf defaults + rimK 400", fg::FilterMethod::fg_hocbf, fg::GuidanceSign::score,
       fg::GuidanceEnd::cleared, 400.0, 10.0},
      {"fg-hocbf defaults + rimK 400 + hold-pd", fg::FilterMethod::fg_hocbf, fg::GuidanceSign::score,
       fg::GuidanceEnd::cleared, 400.0, 10.0, true},
  };
  const int count = 200;
  for (const Variant& v : variants) {
    std::vector<double> d;
    int guided = 0;
    for (int seed = 1; seed <= count; ++seed) {
      const fg::RandomScene sc = fg::random_scene(static_cast<std::uint64_t>(seed) * 7919u);
      fg::PointRobot robot;
      fg::FilterOptions opt;
      opt.method = v.method;
      opt.guidance_mode = fg::GuidanceMode::paper;  // the variants are the paper guidance's rules
      opt.guidance.sign = v.sign;
      opt.guidance.end = v.end;
      opt.guidance.rim_stiffness = v.rim_stiffness;
      opt.guidance.eta_b = v.eta_b;
      opt.guidance.hold_pd = v.hold_pd;
      const fg::FilterResult r = fg::run_filter(sc.envelope, sc.reference, "scene", robot, opt);
      double e = 0.0;
      for (const auto& s : r.samples) e = std::max(e, (s.p - s.p_ref).norm());
      d.push_back(e);
      for (const auto& ev : r.events) guided += ev.guided ? 1 : 0;
    }
    double mean = 0.0;
    for (double x : d) mean += x / static_cast<double>(d.size());
    std::sort(d.begin(), d.end());
    std::printf("%-42s point, %d scenes: mean detour %.4f m, median %.4f m, p90 %.4f m, guided events %d\n",
                v.name, count, mean, d[d.size() / 2], d[d.size() * 9 / 10], guided);
  }
}

void per_scene() {
  for (int seed = 1; seed <= 200; ++seed) {
    const fg::RandomScene sc = fg::random_scene(static_cast<std::uint64_t>(seed) * 7919u);
    double d[2], fin[2], tmax[2];
    std::vector<fg::GuidanceEvent> ev;
    for (int m = 0; m < 2; ++m) {
      fg::PointRobot robot;
      fg::FilterOptions opt;
      opt.method = m == 0 ? fg::FilterMethod::hocbf : fg::FilterMethod::fg_hocbf;
      const fg::FilterResult r = fg::run_filter(sc.envelope, sc.reference, "scene", robot, opt);
      d[m] = 0.0;
      for (const auto& s : r.samples)
        if ((s.p - s.p_ref).norm() > d[m]) {
          d[m] = (s.p - s.p_ref).norm();
          tmax[m] = s.t;
        }
      fin[m] = (r.samples.back().p - r.samples.back().p_ref).norm();
      if (m == 1) ev = r.events;
    }
    std::printf("seed %3d nse %d T %.2f hocbf %.4f (t %.2f fin %.4f) fg %.4f (t %.2f fin %.4f)", seed,
                static_cast<int>(sc.envelope.size()), sc.reference.t.back(), d[0], tmax[0], fin[0], d[1],
                tmax[1], fin[1]);
    for (const auto& e : ev)
      std::printf(" | se %d th %.0f g %d ax %d rim %.3f/%.3f t1 %.2f t2 %.2f", e.superellipsoid, e.theta_deg,
                  e.guided, e.axis, e.rim_plus, e.rim_minus, e.t1, e.t2);
    std::printf("\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "per-scene") == 0)
    per_scene();
  else if (argc > 1) {
    std::fprintf(stderr, "usage: detour_bench [per-scene]\n");
    return 2;
  } else
    variants();
  return 0;
}

// Envelope-layer timings (Google Benchmark; never a test). On a ~20,000-point cover-mode cloud
// of the Rotor 37 blade, K = 6: one k-means + fit evaluation per method, the whole alpha search
// + fit, and the mvse baseline. Run: build/bin/fit_bench (the cloud is sampled in process).
#include <benchmark/benchmark.h>

#include <string>

#include "envelope/alpha_search.hpp"
#include "envelope/fit_envelope.hpp"
#include "envelope/kmeans.hpp"
#include "envelope/sample_surface.hpp"
#include "formats/ply.hpp"

namespace {

struct Cloud {
  fg::PointCloud cloud;
  double cover_radius = 0;
};

const Cloud& blade() {
  static const Cloud c = [] {
    Cloud out;
    std::string path = std::string(FG_SOURCE_DIR) + "/testdata/rotor37_blade.stl";
    if (FILE* f = std::fopen(path.c_str(), "rb")) std::fclose(f);
    else path = "/work/shared/blades/meshes/rotor37_blade.stl";
    fg::SurfaceSampleOptions o;
    const fg::SurfaceSampleResult r = fg::sample_surface(path, o);
    out.cloud = r.cloud;
    out.cover_radius = r.cover_radius;
    return out;
  }();
  return c;
}

void evaluation(benchmark::State& st, fg::FitMethod m) {
  const Cloud& c = blade();
  fg::KMeansOptions ko;
  ko.k = 6, ko.alpha = 0.5;
  fg::FitEnvelopeOptions fo;
  fo.fit.method = m;
  fo.cover_radius = c.cover_radius;
  fo.fit.thickness = 0.002;  // fixed: the measurement is a one-off, not part of an evaluation
  double v = 0;
  for (auto _ : st) {
    const auto km = fg::normal_kmeans(c.cloud.points, c.cloud.normals, ko);
    const auto r = fg::fit_envelope(c.cloud.points, c.cloud.normals, km.labels, fo);
    v = r.total_volume;
    benchmark::DoNotOptimize(v);
  }
  st.counters["points"] = static_cast<double>(c.cloud.size());
  st.counters["volume_cm3"] = v * 1e6;
}

void BM_KMeansOnly(benchmark::State& st) {
  const Cloud& c = blade();
  fg::KMeansOptions ko;
  ko.k = 6, ko.alpha = 0.5;
  int it = 0;
  for (auto _ : st) it = fg::normal_kmeans(c.cloud.points, c.cloud.normals, ko).iterations;
  st.counters["iterations"] = it;
}

void BM_AlphaSearch(benchmark::State& st, fg::AlphaSearchMethod m) {
  const Cloud& c = blade();
  fg::AlphaSearchOptions o;
  o.kmeans.k = 6;
  o.method = m;
  o.fit.cover_radius = c.cover_radius;
  o.fit.fit.thickness = 0.002;
  double v = 0, a = 0;
  for (auto _ : st) {
    const auto r = fg::search_alpha(c.cloud.points, c.cloud.normals, o);
    v = r.volume, a = r.alpha;
  }
  st.counters["alpha"] = a;
  st.counters["volume_cm3"] = v * 1e6;
}

BENCHMARK(BM_KMeansOnly)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(evaluation, paper, fg::FitMethod::paper)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(evaluation, optimal, fg::FitMethod::optimal)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(evaluation, sphere, fg::FitMethod::sphere)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(evaluation, mvse, fg::FitMethod::mvse)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_AlphaSearch, brent, fg::AlphaSearchMethod::brent)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_AlphaSearch, ga, fg::AlphaSearchMethod::ga)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();

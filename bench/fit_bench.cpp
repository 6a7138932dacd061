// Envelope-layer timings (Google Benchmark; never a test) on the clouds of
// `fg-sample <blade> --points 20000 --seed 1` (sampled in process), K = 6: k-means alone, one
// k-means + fit evaluation per objective (the fast proxy of fit_proxy.hpp and every fg-fit
// method), the whole alpha search per method and objective, and our whole chain (search + final
// optimal fit) against the MVSE baseline (Euclidean k-means + mvse fit), timed side by side.
// Wall-clock times (the fits run their clusters on threads). Run: build/bin/fit_bench
// `fit_bench --study` instead prints the objective study of alpha_search.hpp (proxy vs full
// volumes on an 11-point alpha grid with Spearman's rank correlation, searches with either
// objective, budgets, ga vs brent over seeds) on rotor37 and rotor67.
// Note: no benchmark::DoNotOptimize on the doubles reported: with GCC 12 and benchmark 1.7 its
// "+m,r" constraint on a non-const double returned garbage (the old volume_cm3 = -1.2e36);
// the fits have side effects and cannot be optimised away anyway.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <string>

#include "envelope/fit/alpha_search.hpp"
#include "envelope/fit/fit_envelope.hpp"
#include "envelope/fit/fit_proxy.hpp"
#include "envelope/fit/kmeans.hpp"
#include "envelope/sample/sample_surface.hpp"
#include "envelope/fit/thickness.hpp"
#include "formats/ply.hpp"

namespace {

struct Cloud {
  fg::PointCloud cloud;
  double thickness = 0;
};

Cloud load(const std::string& file) {
  Cloud out;
  const std::string path = std::string(FG_SOURCE_DIR) + "/testdata/" + file;  // bundled meshes only
  fg::SurfaceSampleOptions o;
  o.sample.mode = fg::SampleMode::uniform;
  o.sample.points = 20000;
  o.sample.seed = 1;
  out.cloud = fg::sample_surface(path, o).cloud;
  // Measured once, as search_alpha does: a property of the cloud, not of an evaluation.
  out.thickness = fg::measure_thickness(out.cloud.points, out.cloud.normals).thickness;
  return out;
}

const Cloud& rotor37() {
  static const Cloud c = load("rotor37_blade.stl");
  return c;
}
const Cloud& rotor67() {
  static const Cloud c = load("rotor67_blade.stl");
  return c;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

fg::FitEnvelopeOptions fit_options(const Cloud& c, fg::FitMethod m) {
  fg::FitEnvelopeOptions fo;
  fo.fit.method = m;
  fo.fit.thickness = c.thickness;
  return fo;
}

void BM_KMeans(benchmark::State& st) {
  const Cloud& c = rotor37();
  fg::KMeansOptions ko;
  ko.k = 6, ko.alpha = 0.5;
  int it = 0;
  for (auto _ : st) it = fg::normal_kmeans(c.cloud.points, c.cloud.normals, ko).iterations;
  st.counters["iterations"] = it;
}

// objective: "proxy" or an fg-fit method.
void BM_Evaluation(benchmark::State& st, const char* objective) {
  const Cloud& c = rotor37();
  fg::KMeansOptions ko;
  ko.k = 6, ko.alpha = 0.5;
  const std::string o = objective;
  const fg::FitMethod m = o == "paper"    ? fg::FitMethod::paper
                          : o == "sphere" ? fg::FitMethod::sphere
                          : o == "mvse"   ? fg::FitMethod::mvse
                                          : fg::FitMethod::optimal;
  const fg::FitEnvelopeOptions fo = fit_options(c, m);
  double v = 0;
  for (auto _ : st) {
    const auto km = fg::normal_kmeans(c.cloud.points, c.cloud.normals, ko);
    const auto r = o == "proxy" ? fg::fit_envelope_proxy(c.cloud.points, c.cloud.normals, km.labels, fo)
                                : fg::fit_envelope(c.cloud.points, c.cloud.normals, km.labels, fo);
    v = r.total_volume;
  }
  st.counters["points"] = static_cast<double>(c.cloud.size());
  st.counters["volume_cm3"] = v * 1e6;
}

// The fit alone at a fixed clustering (k-means outside the timing).
void BM_FitOnly(benchmark::State& st, const char* objective) {
  const Cloud& c = rotor37();
  fg::KMeansOptions ko;
  ko.k = 6, ko.alpha = 0.5;
  const auto km = fg::normal_kmeans(c.cloud.points, c.cloud.normals, ko);
  const bool proxy = std::string(objective) == "proxy";
  const fg::FitEnvelopeOptions fo = fit_options(c, fg::FitMethod::optimal);
  double v = 0;
  for (auto _ : st) {
    const auto r = proxy ? fg::fit_envelope_proxy(c.cloud.points, c.cloud.normals, km.labels, fo)
                         : fg::fit_envelope(c.cloud.points, c.cloud.normals, km.labels, fo);
    v = r.total_volume;
  }
  st.counters["volume_cm3"] = v * 1e6;
}

fg::AlphaSearchOptions search_options(fg::AlphaSearchMethod m, fg::AlphaObjective obj) {
  fg::AlphaSearchOptions o;  // the fg-cluster defaults: K 6, seed 1, budget as the header says
  o.kmeans.k = 6;
  o.method = m;
  o.objective = obj;
  o.rerank = 0;  // the search alone (BM_ChainVsMvse sets the re-ranking itself)
  return o;
}

void BM_AlphaSearch(benchmark::State& st, fg::AlphaSearchMethod m, fg::AlphaObjective obj) {
  const Cloud& c = rotor37();
  const fg::AlphaSearchOptions o = search_options(m, obj);
  double v = 0, a = 0, n = 0;
  for (auto _ : st) {  // thickness measured inside, as fg-cluster runs it
    const auto r = fg::search_alpha(c.cloud.points, c.cloud.normals, o);
    v = r.volume, a = r.alpha, n = r.evaluations;
  }
  st.counters["alpha"] = a;
  st.counters["evaluations"] = n;
  st.counters["objective_cm3"] = v * 1e6;
}

// Our chain (default search + final optimal fit, as fg-cluster | fg-fit) and the MVSE baseline
// (alpha = 0 k-means + mvse fit), each timed in the same iteration; ratio = mvse / ours.
// rerank: the search's re-ranking by the full fit (default 2; 0 = the proxy search alone).
void BM_ChainVsMvse(benchmark::State& st, int rerank) {
  const Cloud& c = rotor37();
  fg::AlphaSearchOptions o = search_options(fg::AlphaSearchOptions{}.method, fg::AlphaObjective::fast);
  o.rerank = rerank;
  double t_ours = 0, t_mvse = 0, v_ours = 0, v_mvse = 0, enclosed = 0;
  for (auto _ : st) {
    auto t0 = std::chrono::steady_clock::now();
    const auto s = fg::search_alpha(c.cloud.points, c.cloud.normals, o);
    fg::FitEnvelopeOptions fo = o.fit;  // fg-fit measures the thickness itself
    const auto f = fg::fit_envelope(c.cloud.points, c.cloud.normals, s.clustering.labels, fo);
    t_ours = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    fg::KMeansOptions ko = o.kmeans;
    ko.alpha = 0.0;
    const auto km = fg::normal_kmeans(c.cloud.points, c.cloud.normals, ko);
    fo.fit.method = fg::FitMethod::mvse;
    const auto g = fg::fit_envelope(c.cloud.points, c.cloud.normals, km.labels, fo);
    t_mvse = seconds_since(t0);
    v_ours = f.total_volume, v_mvse = g.total_volume;
    enclosed = g.status == fg::FitEnvelopeResult::Status::ok && g.max_level <= 1.0;
  }
  st.counters["ours_ms"] = t_ours * 1e3;
  st.counters["mvse_ms"] = t_mvse * 1e3;
  st.counters["time_ratio"] = t_mvse / t_ours;
  st.counters["ours_cm3"] = v_ours * 1e6;
  st.counters["mvse_cm3"] = v_mvse * 1e6;
  st.counters["mvse_encloses"] = enclosed;
}

BENCHMARK(BM_KMeans)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_FitOnly, proxy, "proxy")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_FitOnly, optimal, "optimal")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Evaluation, proxy, "proxy")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Evaluation, optimal, "optimal")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Evaluation, paper, "paper")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Evaluation, sphere, "sphere")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Evaluation, mvse, "mvse")->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(BM_AlphaSearch, ga_fast, fg::AlphaSearchMethod::ga, fg::AlphaObjective::fast)
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);
BENCHMARK_CAPTURE(BM_AlphaSearch, brent_fast, fg::AlphaSearchMethod::brent, fg::AlphaObjective::fast)
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);
BENCHMARK_CAPTURE(BM_AlphaSearch, ga_full, fg::AlphaSearchMethod::ga, fg::AlphaObjective::full)
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK_CAPTURE(BM_AlphaSearch, brent_full, fg::AlphaSearchMethod::brent, fg::AlphaObjective::full)
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK_CAPTURE(BM_ChainVsMvse, rerank2, 2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1)->Repetitions(5);
BENCHMARK_CAPTURE(BM_ChainVsMvse, rerank0, 0)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1)->Repetitions(5);

// ---- the objective study (--study) ----

double spearman(const std::vector<double>& x, const std::vector<double>& y) {
  auto ranks = [](const std::vector<double>& v) {
    std::vector<int> idx(v.size());
    std::iota(idx.begin(), idx.end(), 0);
    std::sort(idx.begin(), idx.end(), [&](int a, int b) { return v[a] < v[b]; });
    std::vector<double> r(v.size());
    for (std::size_t i = 0; i < idx.size();) {  // average ranks over ties
      std::size_t j = i;
      while (j + 1 < idx.size() && v[idx[j + 1]] == v[idx[i]]) ++j;
      for (std::size_t k = i; k <= j; ++k) r[idx[k]] = 0.5 * (i + j);
      i = j + 1;
    }
    return r;
  };
  const auto rx = ranks(x), ry = ranks(y);
  const double n = static_cast<double>(x.size()), mx = (n - 1) / 2;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    sxy += (rx[i] - mx) * (ry[i] - mx), sxx += (rx[i] - mx) * (rx[i] - mx), syy += (ry[i] - mx) * (ry[i] - mx);
  return sxy / std::sqrt(sxx * syy);
}

// Final full (optimal) volume at the search's clustering, and the search time.
struct Outcome {
  double alpha, final_cm3, seconds;
  int evaluations;
};
Outcome run_search(const Cloud& c, fg::AlphaSearchOptions o) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto s = fg::search_alpha(c.cloud.points, c.cloud.normals, o);
  const double t = seconds_since(t0);
  const auto f = fg::fit_envelope(c.cloud.points, c.cloud.normals, s.clustering.labels, fit_options(c, fg::FitMethod::optimal));
  return {s.alpha, f.total_volume * 1e6, t, s.evaluations};
}

void study() {
  const std::pair<const char*, const Cloud*> blades[] = {{"rotor37", &rotor37()}, {"rotor67", &rotor67()}};
  for (const auto& [name, c] : blades) {
    std::printf("\n## %s (20000 uniform points, seed 1, K 6, thickness %.6g m)\n", name, c->thickness);
    std::printf("alpha  proxy_cm3  full_cm3  proxy/full  proxy_ms  full_ms\n");
    std::vector<double> pv, fv;
    double best_full = 1e300;
    for (int i = 0; i <= 10; ++i) {
      fg::KMeansOptions ko;
      ko.k = 6, ko.alpha = i / 10.0;
      const auto km = fg::normal_kmeans(c->cloud.points, c->cloud.normals, ko);
      const auto fo = fit_options(*c, fg::FitMethod::optimal);
      auto t0 = std::chrono::steady_clock::now();
      double p = 0, f = 0, tp = 0, tf = 0;
      try {
        p = fg::fit_envelope_proxy(c->cloud.points, c->cloud.normals, km.labels, fo).total_volume * 1e6;
        tp = seconds_since(t0);
        t0 = std::chrono::steady_clock::now();
        f = fg::fit_envelope(c->cloud.points, c->cloud.normals, km.labels, fo).total_volume * 1e6;
        tf = seconds_since(t0);
      } catch (const std::invalid_argument& e) {
        std::printf("%.1f    degenerate: %s\n", ko.alpha, e.what());
        continue;
      }
      pv.push_back(p), fv.push_back(f);
      best_full = std::min(best_full, f);
      std::printf("%.1f   %9.4f  %8.4f  %10.4f  %8.1f  %7.1f\n", ko.alpha, p, f, p / f, tp * 1e3, tf * 1e3);
    }
    std::printf("Spearman rank correlation proxy vs full: %.3f; best full volume on the grid %.4f cm3\n",
                spearman(pv, fv), best_full);

    std::printf("\nsearch (seed = k-means and ga seed)  objective  alpha  evals  final_full_cm3  final/grid_best  search_s\n");
    for (auto m : {fg::AlphaSearchMethod::ga, fg::AlphaSearchMethod::brent})
      for (auto obj : {fg::AlphaObjective::fast, fg::AlphaObjective::full})
        for (std::uint64_t seed : {1, 2, 3}) {
          auto o = search_options(m, obj);
          o.population = 6, o.generations = 2, o.evaluations = 12;
          o.seed = o.kmeans.seed = seed;
          const Outcome r = run_search(*c, o);
          std::printf("%-5s seed %d                       %-4s   %.4f  %5d  %14.4f  %15.4f  %8.2f\n",
                      m == fg::AlphaSearchMethod::ga ? "ga" : "brent", static_cast<int>(seed),
                      obj == fg::AlphaObjective::fast ? "fast" : "full", r.alpha, r.evaluations, r.final_cm3,
                      r.final_cm3 / best_full, r.seconds);
        }

    std::printf("\nbudgets, fast objective (seed 1..5: mean final full volume cm3, mean search s)\n");
    const std::pair<int, int> ga_budgets[] = {{6, 2}, {6, 4}, {8, 6}, {12, 8}};
    for (const auto& [pop, gen] : ga_budgets) {
      double v = 0, t = 0;
      for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        auto o = search_options(fg::AlphaSearchMethod::ga, fg::AlphaObjective::fast);
        o.population = pop, o.generations = gen, o.seed = o.kmeans.seed = seed;
        const Outcome r = run_search(*c, o);
        v += r.final_cm3 / 5, t += r.seconds / 5;
      }
      std::printf("ga %2d x %d = %2d evaluations: %.4f cm3  %.2f s\n", pop, gen, pop * gen, v, t);
    }
    for (int evals : {12, 24, 48, 96}) {
      double v = 0, t = 0;
      for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        auto o = search_options(fg::AlphaSearchMethod::brent, fg::AlphaObjective::fast);
        o.evaluations = evals, o.seed = o.kmeans.seed = seed;
        const Outcome r = run_search(*c, o);
        v += r.final_cm3 / 5, t += r.seconds / 5;
      }
      std::printf("brent %2d evaluations:        %.4f cm3  %.2f s\n", evals, v, t);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "--study") == 0) {
    study();
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

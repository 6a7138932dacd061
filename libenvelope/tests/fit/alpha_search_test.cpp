#include "envelope/fit/alpha_search.hpp"

#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <cstdio>

#include "synthetic_shell.hpp"

namespace {

constexpr double kNearBestFactor = 1.25;

fg::AlphaSearchOptions options(fg::AlphaSearchMethod m, const fgtest::Shell& s) {
  fg::AlphaSearchOptions o;
  o.kmeans.k = 3;
  o.fit.cover_radius = s.cover_radius;
  o.fit.fit.evaluations = 20;
  o.method = m;
  o.evaluations = 10;
  o.population = 4;
  o.generations = 3;
  return o;
}

// Re-ranking: the result is the re-ranked candidate of smallest full volume (recomputed
// independently), the candidates are the `rerank` best proxy alphas plus alpha 0 and alpha 0 at
// the restart seeds (with restart_best also the best proxy alpha at those seeds), and the result
// is never worse than alpha 0 (at the given seed) under the full fit, nor than the same search
// without restart_best (its candidates are a prefix).
TEST(AlphaSearch, RerankedResultIsTheBestFullFit) {
  const fgtest::Shell s = fgtest::make_shell(6, 4);
  int exercised = 0;  // searches where restart_best added candidates (best proxy alpha not 0)
  for (auto m : {fg::AlphaSearchMethod::brent, fg::AlphaSearchMethod::ga})
    for (int restarts : {0, 2})
      for (bool restart_best : {false, true}) {
      auto o = options(m, s);
      o.objective = fg::AlphaObjective::fast;
      o.rerank = 2;
      o.restarts = restarts;
      o.restart_best = restart_best;
      if (restart_best) o.kmeans.k = 4;  // on this shell, K 4's best proxy alpha is not 0
      const auto r = fg::search_alpha(s.points, s.normals, o);
      ASSERT_EQ(r.status, fg::AlphaSearchResult::Status::ok);
      ASSERT_TRUE(r.volume_is_full);
      // Expected candidates from the history: the two smallest proxy volumes, and 0; then the restarts.
      std::vector<std::pair<double, double>> h;
      for (const auto& [a, v] : r.history) h.emplace_back(v, a);
      std::sort(h.begin(), h.end());
      std::vector<double> want = {h[0].second, h[1].second};
      if (std::find(want.begin(), want.end(), 0.0) == want.end()) want.push_back(0.0);
      std::sort(want.begin(), want.end());
      std::vector<std::uint64_t> want_seeds(want.size(), o.kmeans.seed);
      for (int k = 1; k <= restarts; ++k) want.push_back(0.0), want_seeds.push_back(o.kmeans.seed + k);
      if (restart_best && h[0].second != 0.0)
        for (int k = 1; k <= restarts; ++k) want.push_back(h[0].second), want_seeds.push_back(o.kmeans.seed + k);
      if (restart_best && restarts > 0 && h[0].second != 0.0) ++exercised;
      std::vector<double> got;
      for (const auto& [a, v] : r.reranked) got.push_back(a);
      EXPECT_EQ(got, want);
      EXPECT_EQ(r.reranked_seeds, want_seeds);
      double best = 1e300, at0 = 0;
      for (std::size_t i = 0; i < want.size(); ++i) {
        fg::KMeansOptions ko = o.kmeans;
        ko.alpha = want[i], ko.seed = want_seeds[i];
        const auto km = fg::normal_kmeans(s.points, s.normals, ko);
        const double v = fg::fit_envelope(s.points, s.normals, km.labels, o.fit).total_volume;
        EXPECT_EQ(v, r.reranked[i].second) << "candidate " << i;
        if (want[i] == 0.0 && want_seeds[i] == o.kmeans.seed) at0 = v;
        if (v < best) best = v;
        if (want[i] == r.alpha && want_seeds[i] == r.seed) {
          EXPECT_EQ(km.labels, r.clustering.labels);
        }
      }
      EXPECT_EQ(r.volume, best);
      EXPECT_LE(r.volume, at0);
      const auto again = fg::search_alpha(s.points, s.normals, o);
      EXPECT_EQ(again.alpha, r.alpha);
      EXPECT_EQ(again.seed, r.seed);
      EXPECT_EQ(again.volume, r.volume);
      if (restart_best) {
        o.restart_best = false;
        EXPECT_LE(r.volume, fg::search_alpha(s.points, s.normals, o).volume);
      }
    }
  EXPECT_GT(exercised, 0) << "no search had a best proxy alpha other than 0: restart_best untested";
}

TEST(AlphaSearch, ResultIsTheBestEvaluatedAndReproducible) {
  const fgtest::Shell s = fgtest::make_shell(6, 4);
  for (auto obj : {fg::AlphaObjective::fast, fg::AlphaObjective::full})
  for (auto m : {fg::AlphaSearchMethod::brent, fg::AlphaSearchMethod::ga}) {
    auto o = options(m, s);
    o.objective = obj;
    o.rerank = 0;  // the search alone (re-ranking: RerankedResultIsTheBestFullFit)
    const auto r = fg::search_alpha(s.points, s.normals, o);
    ASSERT_EQ(r.status, fg::AlphaSearchResult::Status::ok);
    EXPECT_LE(r.evaluations, m == fg::AlphaSearchMethod::ga ? 12 : 10);
    EXPECT_EQ(r.evaluations, static_cast<int>(r.history.size()));
    double best = 1e300;
    for (const auto& [a, v] : r.history) {
      EXPECT_GE(a, 0.0);
      EXPECT_LE(a, 1.0);
      best = std::min(best, v);
    }
    EXPECT_EQ(r.volume, best);
    // Independent recomputation of the objective at the chosen alpha.
    fg::KMeansOptions ko = o.kmeans;
    ko.alpha = r.alpha;
    const auto km = fg::normal_kmeans(s.points, s.normals, ko);
    EXPECT_EQ(km.labels, r.clustering.labels);
    const auto f = obj == fg::AlphaObjective::fast ? fg::fit_envelope_proxy(s.points, s.normals, km.labels, o.fit)
                                                   : fg::fit_envelope(s.points, s.normals, km.labels, o.fit);
    EXPECT_EQ(f.total_volume, r.volume);
    const auto again = fg::search_alpha(s.points, s.normals, o);
    EXPECT_EQ(again.alpha, r.alpha);
    EXPECT_EQ(again.history, r.history);
  }
}

TEST(AlphaSearch, BrentStartsWithTheGrid) {
  const fgtest::Shell s = fgtest::make_shell(6, 4);
  auto o = options(fg::AlphaSearchMethod::brent, s);
  o.evaluations = 12;
  const auto r = fg::search_alpha(s.points, s.normals, o);
  ASSERT_GE(r.history.size(), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(r.history[i].first, i / 5.0);
}

TEST(AlphaSearch, DeterministicAcrossThreadCounts) {
  const fgtest::Shell s = fgtest::make_shell(6, 4);
  for (auto obj : {fg::AlphaObjective::fast, fg::AlphaObjective::full}) {
    auto o = options(fg::AlphaSearchMethod::ga, s);
    o.objective = obj;
    const auto a = fg::search_alpha(s.points, s.normals, o);
    o.parallel = false;
    const auto b = fg::search_alpha(s.points, s.normals, o);
    o.parallel = true;
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    const auto c = fg::search_alpha(s.points, s.normals, o);
    EXPECT_EQ(a.history, b.history);
    EXPECT_EQ(a.history, c.history);
    EXPECT_EQ(a.clustering.labels, c.clustering.labels);
  }
}

// The proxy objective is only useful if searching it lands where searching the real volume
// would: the full (optimal) volume at the alpha the default search (brent, 12 evaluations) picks,
// against the best of an 11-point grid of full fits. 1.25: the bundled blades gave at most 1.14
// (fit_bench --study, seeds 1-3, alpha_search.hpp). ga at this budget reached 2.65 there, so it
// is only printed.
TEST(AlphaSearch, FastObjectiveFindsANearBestAlpha) {
  const fgtest::Shell s = fgtest::make_shell(6, 4);
  auto o = options(fg::AlphaSearchMethod::brent, s);
  o.objective = fg::AlphaObjective::fast;
  o.evaluations = 12;
  double grid_best = 1e300;
  for (int i = 0; i <= 10; ++i) {
    fg::KMeansOptions ko = o.kmeans;
    ko.alpha = i / 10.0;
    const auto km = fg::normal_kmeans(s.points, s.normals, ko);
    grid_best = std::min(grid_best, fg::fit_envelope(s.points, s.normals, km.labels, o.fit).total_volume);
  }
  for (auto m : {fg::AlphaSearchMethod::brent, fg::AlphaSearchMethod::ga}) {
    o.method = m;
    const auto r = fg::search_alpha(s.points, s.normals, o);
    ASSERT_EQ(r.status, fg::AlphaSearchResult::Status::ok);
    const double v = fg::fit_envelope(s.points, s.normals, r.clustering.labels, o.fit).total_volume;
    std::printf("search %d: alpha %.4f full volume %.6g, grid best %.6g, ratio %.4f\n", int(m), r.alpha, v, grid_best,
                v / grid_best);
    if (m == fg::AlphaSearchMethod::brent) {
      EXPECT_LE(v, kNearBestFactor * grid_best);
    }
  }
}

TEST(AlphaSearch, RejectsBadArguments) {
  const fgtest::Shell s = fgtest::make_shell(6, 4);
  auto o = options(fg::AlphaSearchMethod::brent, s);
  o.kmeans.k = static_cast<int>(s.points.size()) + 1;
  EXPECT_THROW(fg::search_alpha(s.points, s.normals, o), std::invalid_argument);
  o.kmeans.k = 3;
  o.evaluations = 0;
  EXPECT_THROW(fg::search_alpha(s.points, s.normals, o), std::invalid_argument);
}
}  // namespace

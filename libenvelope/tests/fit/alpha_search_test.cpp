#include "envelope/alpha_search.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "synthetic_shell.hpp"

namespace {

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

TEST(AlphaSearch, ResultIsTheBestEvaluatedAndReproducible) {
  const fgtest::Shell s = fgtest::make_shell(6, 4);
  for (auto m : {fg::AlphaSearchMethod::brent, fg::AlphaSearchMethod::ga}) {
    const auto o = options(m, s);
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
    const auto f = fg::fit_envelope(s.points, s.normals, km.labels, o.fit);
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

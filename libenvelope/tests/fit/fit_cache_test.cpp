#include "envelope/fit/fit_cache.hpp"

#include <gtest/gtest.h>

#include "envelope/fit/alpha_search.hpp"
#include "envelope/fit/fit_envelope.hpp"
#include "envelope/fit/kmeans.hpp"
#include "synthetic_shell.hpp"

namespace {

bool same(const fg::SuperEllipsoid& a, const fg::SuperEllipsoid& b) {  // bitwise
  return a.center == b.center && a.rotation == b.rotation && a.semi_axes == b.semi_axes &&
         a.exponent == b.exponent;
}

struct Case {
  fgtest::Shell s = fgtest::make_shell();
  std::vector<int> labels;
  Case() {
    fg::KMeansOptions ko;
    ko.k = 4, ko.alpha = 0.0;
    labels = fg::normal_kmeans(s.points, s.normals, ko).labels;
  }
};

TEST(FitCache, CommentReadsBackToTheSameDigestAndShape) {
  const Case c;
  const fg::FitEnvelopeResult r = fg::fit_envelope(c.s.points, c.s.normals, c.labels);
  ASSERT_EQ(r.fitted.size(), r.superellipsoids.size());
  std::vector<std::string> comments{"fghocbf cluster k 4", "fghocbf fit 0123", "fghocbf fit zz"};
  for (const auto& k : r.fitted) comments.push_back(fg::known_fit_comment(k));
  comments.push_back(fg::known_fit_comment(r.fitted[0]) + " 7");  // one token too many: skipped
  {  // one shape number changed (the exponent becomes 7, still a valid shape): the checksum fails
    std::string edited = fg::known_fit_comment(r.fitted[0]);
    const std::size_t sum = edited.rfind(' '), n = edited.rfind(' ', sum - 1);
    edited.replace(n + 1, sum - n - 1, "7");
    comments.push_back(edited);
  }
  {  // the checksum itself damaged
    std::string damaged = fg::known_fit_comment(r.fitted[0]);
    damaged.back() = damaged.back() == '0' ? '1' : '0';
    comments.push_back(damaged);
  }
  const std::vector<fg::KnownFit> back = fg::read_known_fits(comments);
  ASSERT_EQ(back.size(), r.fitted.size());
  for (std::size_t k = 0; k < back.size(); ++k) {
    EXPECT_EQ(back[k].digest, r.fitted[k].digest);
    EXPECT_TRUE(same(back[k].shape, r.fitted[k].shape));
  }
}

TEST(FitCache, DigestChangesWithThePointsAndTheOptions) {
  const Case c;
  std::vector<Eigen::Vector3d> P(c.s.points.begin(), c.s.points.begin() + 50);
  const Eigen::Vector3d n(0, 0, 1);
  fg::FitOptions o;
  o.thickness = 0.01;
  const std::uint64_t d = fg::cluster_digest(P, n, P, o);
  EXPECT_EQ(d, fg::cluster_digest(P, n, P, o));
  fg::FitOptions o2 = o;
  o2.evaluations = 61;
  EXPECT_NE(d, fg::cluster_digest(P, n, P, o2));
  o2 = o, o2.method = fg::FitMethod::mvse;
  EXPECT_NE(d, fg::cluster_digest(P, n, P, o2));
  auto Q = P;
  Q[7].x() = std::nextafter(Q[7].x(), 1.0);
  EXPECT_NE(d, fg::cluster_digest(Q, n, Q, o));
}

// A second fit_envelope given the first one's fits takes them and writes the same envelope,
// serial or parallel; a known shape that does not enclose its cluster is refitted instead.
TEST(FitCache, KnownFitsGiveTheColdFitBitForBit) {
  const Case c;
  fg::FitEnvelopeOptions fo;
  const fg::FitEnvelopeResult cold = fg::fit_envelope(c.s.points, c.s.normals, c.labels, fo);
  ASSERT_EQ(cold.status, fg::FitEnvelopeResult::Status::ok);
  EXPECT_EQ(cold.reused, 0);
  for (bool parallel : {true, false}) {
    fg::FitEnvelopeOptions f2 = fo;
    f2.parallel = parallel;
    f2.known = &cold.fitted;
    const fg::FitEnvelopeResult warm = fg::fit_envelope(c.s.points, c.s.normals, c.labels, f2);
    EXPECT_EQ(warm.reused, static_cast<int>(cold.superellipsoids.size()));
    ASSERT_EQ(warm.superellipsoids.size(), cold.superellipsoids.size());
    for (std::size_t k = 0; k < cold.superellipsoids.size(); ++k)
      EXPECT_TRUE(same(warm.superellipsoids[k], cold.superellipsoids[k])) << k;
    EXPECT_EQ(warm.total_volume, cold.total_volume);
  }
  std::vector<fg::KnownFit> shrunk = cold.fitted;
  shrunk[0].shape.semi_axes *= 0.5;
  fg::FitEnvelopeOptions f3 = fo;
  f3.known = &shrunk;
  const fg::FitEnvelopeResult r3 = fg::fit_envelope(c.s.points, c.s.normals, c.labels, f3);
  EXPECT_EQ(r3.reused, static_cast<int>(cold.superellipsoids.size()) - 1);
  EXPECT_TRUE(same(r3.superellipsoids[0], cold.superellipsoids[0]));
  fg::FitEnvelopeOptions f4 = fo;
  f4.fit.evaluations = 30;  // other options: another digest, nothing taken
  f4.known = &cold.fitted;
  EXPECT_EQ(fg::fit_envelope(c.s.points, c.s.normals, c.labels, f4).reused, 0);
}

// The alpha search hands down the full fit of the clustering it returns (its re-ranking).
TEST(FitCache, AlphaSearchWinnerIsFittedInFull) {
  const Case c;
  fg::AlphaSearchOptions so;
  so.kmeans.k = 4;
  so.evaluations = 6;
  const fg::AlphaSearchResult r = fg::search_alpha(c.s.points, c.s.normals, so);
  ASSERT_EQ(r.status, fg::AlphaSearchResult::Status::ok);
  ASSERT_TRUE(r.volume_is_full);
  fg::FitEnvelopeOptions fo;
  fo.known = &r.fit.fitted;
  const fg::FitEnvelopeResult again = fg::fit_envelope(c.s.points, c.s.normals, r.clustering.labels, fo);
  EXPECT_EQ(again.reused, static_cast<int>(again.superellipsoids.size()));
  EXPECT_EQ(again.total_volume, r.volume);
}

}  // namespace

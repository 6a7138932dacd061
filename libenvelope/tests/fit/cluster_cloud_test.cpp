#include "envelope/fit/cluster_cloud.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "envelope/fit/cluster_components.hpp"
#include "envelope/fit/fit_envelope.hpp"
#include "formats/envelope_json.hpp"
#include "synthetic_sector.hpp"

namespace {
using fg::ClusterCloudOptions;
using fg::ClusterCloudResult;
using Status = ClusterCloudResult::Status;
using fg::test::make_sector;
using fg::test::Sector;

ClusterCloudOptions fast_options(int k) {
  ClusterCloudOptions o;
  o.search.kmeans.k = k;
  o.search.evaluations = 4;
  o.search.rerank = 0;
  o.search.parallel = false;
  return o;
}

TEST(ClusterCloud, KOutsideOneToNIsAStatus) {
  const Sector s = make_sector(1, 0.0, 1);
  for (const int k : {0, -3, static_cast<int>(s.points.size()) + 1}) {
    const ClusterCloudResult c = fg::cluster_cloud(s.points, s.normals, s.faces, fast_options(k));
    EXPECT_EQ(c.status, Status::k_out_of_range) << k;
    EXPECT_TRUE(c.km.labels.empty());
  }
}

TEST(ClusterCloud, FacesWithACoverRadiusIsAStatus) {
  const Sector s = make_sector(1, 0.0, 1);
  ClusterCloudOptions o = fast_options(2);
  o.search.fit.cover_radius = 0.001;
  EXPECT_EQ(fg::cluster_cloud(s.points, s.normals, s.faces, o).status, Status::faces_and_cover_radius);
  // Without faces the cover radius is the cloud's own (a cover-mode cloud): fine.
  o.alpha = 0.0;
  EXPECT_EQ(fg::cluster_cloud(s.points, s.normals, {}, o).status, Status::ok);
}

TEST(ClusterCloud, FixedAlphaIsNormalKMeansAtThatAlpha) {
  const Sector s = make_sector(1, 0.0, 2);
  ClusterCloudOptions o = fast_options(3);
  o.alpha = 0.25;
  const ClusterCloudResult c = fg::cluster_cloud(s.points, s.normals, s.faces, o);
  ASSERT_EQ(c.status, Status::ok);
  fg::KMeansOptions km = o.search.kmeans;
  km.alpha = 0.25;
  const fg::KMeansResult direct = fg::normal_kmeans(s.points, s.normals, km);
  EXPECT_EQ(c.km.labels, direct.labels);
  EXPECT_EQ(c.km.iterations, direct.iterations);
  EXPECT_EQ(c.alpha, 0.25);
  EXPECT_EQ(c.parts, 1);
  EXPECT_EQ(c.k, 3);
  EXPECT_EQ(c.evaluations, 0);
}

TEST(ClusterCloud, SearchIsSearchAlphaWithTheFacesEnclosed) {
  const Sector s = make_sector(1, 0.0, 2);
  const ClusterCloudOptions o = fast_options(3);
  const ClusterCloudResult c = fg::cluster_cloud(s.points, s.normals, s.faces, o);
  ASSERT_EQ(c.status, Status::ok);
  fg::AlphaSearchOptions so = o.search;
  so.fit.faces = &s.faces;
  const fg::AlphaSearchResult direct = fg::search_alpha(s.points, s.normals, so);
  EXPECT_EQ(c.km.labels, direct.clustering.labels);
  EXPECT_EQ(c.alpha, direct.alpha);
  EXPECT_EQ(c.volume, direct.volume);
  EXPECT_EQ(c.evaluations, direct.evaluations);
  EXPECT_EQ(c.history, direct.history);
}

TEST(ClusterCloud, SeparatePartsArePartByPartUnlessWhole) {
  const Sector s = make_sector(3, 0.012, 2);
  ClusterCloudOptions o = fast_options(6);
  o.alpha = 0.0;
  const ClusterCloudResult c = fg::cluster_cloud(s.points, s.normals, s.faces, o);
  ASSERT_EQ(c.status, Status::ok);
  EXPECT_EQ(c.parts, 3);
  ASSERT_EQ(c.part_alphas.size(), 3u);
  fg::ComponentClusterOptions co;
  co.search = o.search;
  co.search_alpha = false;
  co.search.kmeans.alpha = 0.0;
  EXPECT_EQ(c.km.labels, fg::cluster_components(s.points, s.normals, s.faces, co).labels);
  for (std::size_t i = 0; i < s.points.size(); ++i)  // no cluster spans two plates
    for (std::size_t j = 0; j < s.points.size(); j += 7)
      if (c.km.labels[i] == c.km.labels[j]) {
        ASSERT_EQ(s.plate[i], s.plate[j]);
      }
  o.split_parts = false;
  const ClusterCloudResult whole = fg::cluster_cloud(s.points, s.normals, s.faces, o);
  ASSERT_EQ(whole.status, Status::ok);
  EXPECT_EQ(whole.parts, 1);
  EXPECT_TRUE(whole.part_alphas.empty());
}

// The parts' re-ranked fits are fits of the whole cloud's clusters (the whole cloud's thickness):
// fit_envelope takes every one of them, and the result is the cold fit's to the bit.
TEST(ClusterCloud, SectorSearchHandsDownEveryClustersFit) {
  const Sector s = make_sector(3, 0.012, 2);
  ClusterCloudOptions o = fast_options(6);
  o.search.rerank = 1;
  o.search.parallel = true;
  const ClusterCloudResult c = fg::cluster_cloud(s.points, s.normals, s.faces, o);
  ASSERT_EQ(c.status, Status::ok);
  ASSERT_EQ(c.parts, 3);
  EXPECT_EQ(c.fitted.size(), 6u);
  fg::FitEnvelopeOptions fo;
  fo.faces = &s.faces;
  const fg::FitEnvelopeResult cold = fg::fit_envelope(s.points, s.normals, c.km.labels, fo);
  fo.known = &c.fitted;
  const fg::FitEnvelopeResult warm = fg::fit_envelope(s.points, s.normals, c.km.labels, fo);
  EXPECT_EQ(warm.reused, 6);
  EXPECT_EQ(cold.reused, 0);
  ASSERT_EQ(warm.superellipsoids.size(), cold.superellipsoids.size());
  for (std::size_t k = 0; k < cold.superellipsoids.size(); ++k) {
    EXPECT_EQ(warm.superellipsoids[k].center, cold.superellipsoids[k].center);
    EXPECT_EQ(warm.superellipsoids[k].rotation, cold.superellipsoids[k].rotation);
    EXPECT_EQ(warm.superellipsoids[k].semi_axes, cold.superellipsoids[k].semi_axes);
    EXPECT_EQ(warm.superellipsoids[k].exponent, cold.superellipsoids[k].exponent);
  }
  o.search.parallel = false;  // the parts one at a time: the same clustering and fits
  const ClusterCloudResult serial = fg::cluster_cloud(s.points, s.normals, s.faces, o);
  EXPECT_EQ(serial.km.labels, c.km.labels);
  ASSERT_EQ(serial.fitted.size(), c.fitted.size());
  for (std::size_t k = 0; k < c.fitted.size(); ++k) EXPECT_EQ(serial.fitted[k].digest, c.fitted[k].digest);
}

TEST(ClusterCloud, KAgainstThePartsAndPerPart) {
  const Sector s = make_sector(3, 0.012, 1);
  ClusterCloudOptions o = fast_options(2);
  o.alpha = 0.0;
  const ClusterCloudResult below = fg::cluster_cloud(s.points, s.normals, s.faces, o);
  EXPECT_EQ(below.status, Status::k_below_parts);
  EXPECT_EQ(below.parts, 3);
  o.k_per_part = true;
  const ClusterCloudResult per = fg::cluster_cloud(s.points, s.normals, s.faces, o);
  ASSERT_EQ(per.status, Status::ok);
  EXPECT_EQ(per.k, 6);
  int max_label = 0;
  for (const int l : per.km.labels) max_label = std::max(max_label, l);
  EXPECT_EQ(max_label, 5);
  o.search.kmeans.k = static_cast<int>(s.points.size()) / 3 + 1;  // x 3 parts > points
  EXPECT_EQ(fg::cluster_cloud(s.points, s.normals, s.faces, o).status, Status::k_per_part_points);
}

TEST(ClusterCloud, KPerPartBeyondTheEnvelopeLimit) {
  const Sector s = make_sector(3, 0.012, 4);  // 3 x 2562 vertices
  ClusterCloudOptions o = fast_options(static_cast<int>(fg::kMaxSuperellipsoids) / 3 + 1);
  o.alpha = 0.0;
  o.k_per_part = true;
  ASSERT_LE(static_cast<std::size_t>(o.search.kmeans.k) * 3, s.points.size());
  const ClusterCloudResult c = fg::cluster_cloud(s.points, s.normals, s.faces, o);
  EXPECT_EQ(c.status, Status::k_per_part_limit);
  EXPECT_TRUE(c.km.labels.empty());
}

TEST(ClusterCloud, NoFeasibleAlphaOnAPartNamesThePart) {
  // K as large as the part: clusters of one or two points cannot be fitted.
  const Sector s = make_sector(2, 0.015, 0);  // 12 vertices per plate
  ClusterCloudOptions o = fast_options(12);
  o.k_per_part = true;
  const ClusterCloudResult c = fg::cluster_cloud(s.points, s.normals, s.faces, o);
  EXPECT_EQ(c.status, Status::no_feasible_alpha);
  EXPECT_EQ(c.failed_part, 0);
}

}  // namespace

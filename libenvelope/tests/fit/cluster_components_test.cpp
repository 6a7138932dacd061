#include "envelope/fit/cluster_components.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <set>

#include "envelope/fit/cluster_cloud.hpp"
#include "envelope/fit/fit_envelope.hpp"
#include "synthetic_sector.hpp"

namespace {
using V = Eigen::Vector3d;
using fg::test::make_sector;
using fg::test::Sector;

TEST(MeshComponents, SeparatePartsAndLoneVertices) {
  // Two triangles sharing an edge, one apart, one vertex on no face.
  const std::vector<std::array<int, 3>> f{{2, 3, 4}, {3, 4, 5}, {0, 6, 7}};
  int c = 0;
  const std::vector<int> part = fg::mesh_components(9, f, &c);
  EXPECT_EQ(c, 4);
  EXPECT_EQ(part, (std::vector<int>{0, 1, 2, 2, 2, 2, 0, 0, 3}));
  EXPECT_THROW(fg::mesh_components(5, f, nullptr), std::invalid_argument);
}

TEST(SplitClusters, SumsToKAtLeastOneEachAndProportional) {
  EXPECT_EQ(fg::split_clusters(20, {100, 100, 100, 100, 100}), (std::vector<int>{4, 4, 4, 4, 4}));
  EXPECT_EQ(fg::split_clusters(3, {1000, 1, 1}), (std::vector<int>{1, 1, 1}));
  EXPECT_THROW(fg::split_clusters(2, {5, 5, 5}), std::invalid_argument);
  EXPECT_THROW(fg::split_clusters(4, {5, 0}), std::invalid_argument);
  for (int k = 4; k < 40; ++k) {
    const std::vector<long> sizes{7, 300, 45, 128};
    const std::vector<int> out = fg::split_clusters(k, sizes);
    int sum = 0;
    for (std::size_t i = 0; i < out.size(); ++i) {
      sum += out[i];
      EXPECT_GE(out[i], 1);
      // Largest remainder: within one of 1 + (K - C) * share.
      const double ideal = 1.0 + (k - 4) * static_cast<double>(sizes[i]) / 480.0;
      EXPECT_LT(std::abs(out[i] - ideal), 1.0) << "k " << k << " part " << i;
    }
    EXPECT_EQ(sum, k);
  }
}

TEST(ClusterComponents, NoClusterSpansTwoPlatesAndEachPartIsItsOwnKMeans) {
  const Sector s = make_sector(3, 0.012);
  fg::ComponentClusterOptions o;
  o.search_alpha = false;
  o.search.kmeans.k = 9;
  o.search.kmeans.alpha = 0.0;
  const fg::ComponentClusterResult r = fg::cluster_components(s.points, s.normals, s.faces, o);
  ASSERT_EQ(r.labels.size(), s.points.size());
  EXPECT_EQ(r.part, s.plate);
  EXPECT_EQ(r.part_k, (std::vector<int>{3, 3, 3}));
  std::vector<std::set<int>> plates_of(9);
  for (std::size_t v = 0; v < s.points.size(); ++v) {
    ASSERT_GE(r.labels[v], 0);
    ASSERT_LT(r.labels[v], 9);
    plates_of[r.labels[v]].insert(s.plate[v]);
  }
  for (int l = 0; l < 9; ++l) EXPECT_EQ(plates_of[l].size(), 1u) << "cluster " << l;
  // Part 1 alone through normal_kmeans gives the same labels, offset by 3.
  std::vector<V> P, N;
  std::vector<std::size_t> idx;
  for (std::size_t v = 0; v < s.points.size(); ++v)
    if (s.plate[v] == 1) P.push_back(s.points[v]), N.push_back(s.normals[v]), idx.push_back(v);
  fg::KMeansOptions ko = o.search.kmeans;
  ko.k = 3;
  const fg::KMeansResult km = fg::normal_kmeans(P, N, ko);
  for (std::size_t j = 0; j < idx.size(); ++j) EXPECT_EQ(r.labels[idx[j]], 3 + km.labels[j]);

  // The whole-cloud k-means on the same sector does join plates (the reason for this function):
  // with 12 mm between plates 40-60 mm tall, some cluster holds points of two plates.
  ko.k = 9;
  const fg::KMeansResult whole = fg::normal_kmeans(s.points, s.normals, ko);
  std::vector<std::set<int>> whole_plates(9);
  for (std::size_t v = 0; v < s.points.size(); ++v) whole_plates[whole.labels[v]].insert(s.plate[v]);
  int spanning = 0;
  for (const auto& p : whole_plates) spanning += p.size() > 1;
  EXPECT_GT(spanning, 0);
}

// area_weights: each part's k-means weighs its vertices by their area share WITHIN the part
// (mesh_vertex_areas of the part's own triangles), checked against normal_kmeans on part 1 alone.
TEST(ClusterComponents, AreaWeightsArePerPartVertexAreas) {
  const Sector s = make_sector(3, 0.012);
  fg::ComponentClusterOptions o;
  o.search_alpha = false;
  o.search.kmeans.k = 9;
  o.search.kmeans.alpha = 0.2;
  o.area_weights = true;
  const fg::ComponentClusterResult r = fg::cluster_components(s.points, s.normals, s.faces, o);
  o.area_weights = false;
  const fg::ComponentClusterResult plain = fg::cluster_components(s.points, s.normals, s.faces, o);
  ASSERT_EQ(r.labels.size(), s.points.size());
  EXPECT_NE(r.labels, plain.labels);  // the tessellation's areas are uneven: the weights matter
  std::vector<V> P, N;
  std::vector<int> local(s.points.size(), -1);
  std::vector<std::size_t> idx;
  for (std::size_t v = 0; v < s.points.size(); ++v)
    if (s.plate[v] == 1) {
      local[v] = static_cast<int>(P.size());
      P.push_back(s.points[v]), N.push_back(s.normals[v]), idx.push_back(v);
    }
  std::vector<std::array<int, 3>> F;
  for (const auto& f : s.faces)
    if (s.plate[f[0]] == 1) F.push_back({local[f[0]], local[f[1]], local[f[2]]});
  const std::vector<double> w = fg::mesh_vertex_areas(P, F);
  fg::KMeansOptions ko = o.search.kmeans;
  ko.k = 3;
  ko.weights = &w;
  const fg::KMeansResult km = fg::normal_kmeans(P, N, ko);
  for (std::size_t j = 0; j < idx.size(); ++j) EXPECT_EQ(r.labels[idx[j]], 3 + km.labels[j]);
}

// One part through cluster_cloud (a fixed alpha): the whole cloud's vertex areas as weights.
TEST(ClusterCloud, AreaWeightsOnOnePartAreTheMeshVertexAreas) {
  const Sector s = make_sector(1, 0.012);
  fg::ClusterCloudOptions o;
  o.search.kmeans.k = 4;
  o.alpha = 0.2;
  o.area_weights = true;
  const fg::ClusterCloudResult r = fg::cluster_cloud(s.points, s.normals, s.faces, o);
  ASSERT_EQ(r.status, fg::ClusterCloudResult::Status::ok);
  const std::vector<double> w = fg::mesh_vertex_areas(s.points, s.faces);
  fg::KMeansOptions ko = o.search.kmeans;
  ko.alpha = 0.2;
  ko.weights = &w;
  EXPECT_EQ(r.km.labels, fg::normal_kmeans(s.points, s.normals, ko).labels);
  ko.weights = nullptr;
  EXPECT_NE(r.km.labels, fg::normal_kmeans(s.points, s.normals, ko).labels);
  // Without faces there are no areas: the flag changes nothing.
  const fg::ClusterCloudResult nofaces = fg::cluster_cloud(s.points, s.normals, {}, o);
  EXPECT_EQ(nofaces.km.labels, fg::normal_kmeans(s.points, s.normals, ko).labels);
}

TEST(ClusterComponents, SearchPerPartEnclosesFacesAndIsDeterministic) {
  const Sector s = make_sector(2, 0.015);
  fg::ComponentClusterOptions o;
  o.search.kmeans.k = 4;
  o.search.population = 3;
  o.search.generations = 2;
  const fg::ComponentClusterResult a = fg::cluster_components(s.points, s.normals, s.faces, o);
  const fg::ComponentClusterResult b = fg::cluster_components(s.points, s.normals, s.faces, o);
  ASSERT_EQ(a.status, fg::ComponentClusterResult::Status::ok);
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_EQ(a.alphas, b.alphas);
  ASSERT_EQ(a.alphas.size(), 2u);
  EXPECT_NEAR(a.volume, a.volumes[0] + a.volumes[1], 1e-18);
  // The full envelope of these labels (faces enclosed exactly) holds every face's vertices in the
  // super-ellipsoid of its owner, and its clusters never mix parts.
  fg::FitEnvelopeOptions fo;
  fo.faces = &s.faces;
  const fg::FitEnvelopeResult f = fg::fit_envelope(s.points, s.normals, a.labels, fo);
  ASSERT_EQ(f.status, fg::FitEnvelopeResult::Status::ok);
  const std::vector<int> owner = fg::face_owners(s.points, a.labels, s.faces);
  for (std::size_t t = 0; t < s.faces.size(); ++t) {
    const auto it = std::find(f.labels.begin(), f.labels.end(), owner[t]);
    ASSERT_NE(it, f.labels.end());
    const fg::SuperEllipsoid& se = f.superellipsoids[it - f.labels.begin()];
    for (int v : s.faces[t]) EXPECT_LE(se.level(s.points[v]), 1.0) << "face " << t;
    EXPECT_EQ(s.plate[s.faces[t][0]], s.plate[s.faces[t][1]]);
  }
}

}  // namespace

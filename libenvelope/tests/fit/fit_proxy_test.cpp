#include "envelope/fit/fit_proxy.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "envelope/fit/kmeans.hpp"
#include "synthetic_shell.hpp"

namespace {
using fgtest::V;

// sigma from the written fields, not SuperEllipsoid::level.
double own_level(const fg::SuperEllipsoid& se, const V& p) {
  const V q = se.rotation.transpose() * (p - se.center);
  double s = 0;
  for (int j = 0; j < 3; ++j) s += std::pow(std::abs(q[j] / se.semi_axes[j]), 2 * se.exponent);
  return s;
}

// Random-ish clusterings of the shell: k-means at several K, alpha and seeds.
std::vector<fg::KMeansResult> clusterings(const fgtest::Shell& s) {
  std::vector<fg::KMeansResult> out;
  for (int K : {2, 3, 5})
    for (double alpha : {0.0, 0.4, 0.9})
      for (std::uint64_t seed : {1, 2}) {
        fg::KMeansOptions ko;
        ko.k = K, ko.alpha = alpha, ko.seed = seed;
        out.push_back(fg::normal_kmeans(s.points, s.normals, ko));
      }
  return out;
}

TEST(FitProxy, UpperBoundOfTheOptimalFitAndEnclosesItsSets) {
  const fgtest::Shell s = fgtest::make_shell(6, 4);
  int checked = 0;
  for (double cover : {0.0, s.cover_radius})
    for (const auto& km : clusterings(s)) {
      fg::FitEnvelopeOptions fo;
      fo.cover_radius = cover;
      fo.fit.evaluations = 30;
      fo.fit.thickness = 0.003;
      const auto p = fg::fit_envelope_proxy(s.points, s.normals, km.labels, fo);
      const auto f = fg::fit_envelope(s.points, s.normals, km.labels, fo);
      ASSERT_EQ(p.status, fg::FitEnvelopeResult::Status::ok);
      ASSERT_EQ(f.status, fg::FitEnvelopeResult::Status::ok);
      // The optimal fit evaluates every proxy pose and keeps its best: never larger.
      EXPECT_GE(p.total_volume, f.total_volume * (1 - 1e-9)) << "cover " << cover;
      ASSERT_EQ(p.labels, f.labels);
      const auto sets = fg::enclosure_sets(s.points, s.normals, km.labels, fo);
      double total = 0;
      for (std::size_t k = 0; k < p.labels.size(); ++k) {
        for (const V& x : sets[p.labels[k]]) ASSERT_LE(own_level(p.superellipsoids[k], x), 1.0);
        for (std::size_t i = 0; i < s.points.size(); ++i)
          if (km.labels[i] == p.labels[k]) {
            ASSERT_LE(own_level(p.superellipsoids[k], s.points[i]), 1.0);
          }
        total += p.superellipsoids[k].volume();
      }
      EXPECT_DOUBLE_EQ(total, p.total_volume);
      ++checked;
    }
  EXPECT_EQ(checked, 36);
}

TEST(FitProxy, MaxLevelIsMaxLevelOverEveryPointAtEveryExponent) {
  // The guarantee check evaluates std::pow only near the maximum (integer 2n); the reported
  // max_level must still be bit for bit max_level() over every point of S and E, and <= 1 - margin.
  const fgtest::Shell s = fgtest::make_shell(6, 4);
  int checked = 0;
  for (double n : {1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0})
    for (double cover : {0.0, s.cover_radius})
      for (int K : {2, 5}) {
        fg::KMeansOptions ko;
        ko.k = K, ko.alpha = 0.4;
        const auto km = fg::normal_kmeans(s.points, s.normals, ko);
        fg::FitEnvelopeOptions fo;
        fo.cover_radius = cover;
        fo.fit.thickness = 0.003;
        fo.fit.paper_exponent = n;  // the proxy's n0
        const auto p = fg::fit_envelope_proxy(s.points, s.normals, km.labels, fo);
        ASSERT_EQ(p.status, fg::FitEnvelopeResult::Status::ok);
        const auto sets = fg::enclosure_sets(s.points, s.normals, km.labels, fo);
        double worst = 0;
        for (std::size_t k = 0; k < p.labels.size(); ++k) {
          EXPECT_EQ(p.superellipsoids[k].exponent, n);
          std::vector<V> own;
          for (std::size_t i = 0; i < s.points.size(); ++i)
            if (km.labels[i] == p.labels[k]) own.push_back(s.points[i]);
          worst = std::max({worst, fg::max_level(p.superellipsoids[k], own),
                            fg::max_level(p.superellipsoids[k], sets[p.labels[k]])});
        }
        EXPECT_EQ(p.max_level, worst) << "n " << n << " cover " << cover << " K " << K;
        EXPECT_LE(p.max_level, 1.0 - fo.fit.level_margin);
        ++checked;
      }
  EXPECT_EQ(checked, 28);
}

TEST(FitProxy, MorePosesNeverWorse) {
  // The pose set of rotations = 8 contains that of 4 (every other angle) and of 1.
  const fgtest::Shell s = fgtest::make_shell(6, 4);
  for (const auto& km : clusterings(s)) {
    fg::FitEnvelopeOptions fo;
    fo.fit.thickness = 0.003;
    fg::ProxyFitOptions p1, p4, p8;
    p1.rotations = 1, p1.pca = false;
    p8.rotations = 8;
    const double v1 = fg::fit_envelope_proxy(s.points, s.normals, km.labels, fo, p1).total_volume;
    const double v4 = fg::fit_envelope_proxy(s.points, s.normals, km.labels, fo, p4).total_volume;
    const double v8 = fg::fit_envelope_proxy(s.points, s.normals, km.labels, fo, p8).total_volume;
    EXPECT_LE(v4, v1 * (1 + 1e-12));
    EXPECT_LE(v8, v4 * (1 + 1e-12));
  }
}

TEST(FitProxy, DeterministicAcrossThreadCounts) {
  const fgtest::Shell s = fgtest::make_shell(6, 4);
  fg::KMeansOptions ko;
  ko.k = 5, ko.alpha = 0.3;
  const auto km = fg::normal_kmeans(s.points, s.normals, ko);
  fg::FitEnvelopeOptions fo;
  fo.cover_radius = s.cover_radius;
  const auto a = fg::fit_envelope_proxy(s.points, s.normals, km.labels, fo);
  fo.parallel = false;
  const auto b = fg::fit_envelope_proxy(s.points, s.normals, km.labels, fo);
  fo.parallel = true;
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const auto c = fg::fit_envelope_proxy(s.points, s.normals, km.labels, fo);
  EXPECT_GT(a.thickness, 0.0);  // measured, as fit_envelope
  for (const auto* r : {&b, &c}) {
    EXPECT_EQ(r->total_volume, a.total_volume);
    ASSERT_EQ(r->superellipsoids.size(), a.superellipsoids.size());
    for (std::size_t k = 0; k < a.superellipsoids.size(); ++k) {
      EXPECT_EQ(r->superellipsoids[k].center, a.superellipsoids[k].center);
      EXPECT_EQ(r->superellipsoids[k].rotation, a.superellipsoids[k].rotation);
      EXPECT_EQ(r->superellipsoids[k].semi_axes, a.superellipsoids[k].semi_axes);
    }
  }
}

TEST(FitProxy, RejectsWhatFitEnvelopeRejects) {
  const fgtest::Shell s = fgtest::make_shell(6, 4);
  std::vector<int> labels(s.points.size(), 0);
  fg::FitEnvelopeOptions fo;
  fg::ProxyFitOptions po;
  po.rotations = 5;
  EXPECT_THROW(fg::fit_envelope_proxy(s.points, s.normals, labels, fo, po), std::invalid_argument);
  labels[0] = 1;  // a single-point cluster
  EXPECT_THROW(fg::fit_envelope_proxy(s.points, s.normals, labels, fo), std::invalid_argument);
  EXPECT_THROW(fg::fit_envelope(s.points, s.normals, labels, fo), std::invalid_argument);
  labels[0] = -1;
  EXPECT_THROW(fg::fit_envelope_proxy(s.points, s.normals, labels, fo), std::invalid_argument);
  labels[0] = 0;
  fo.cover_radius = -1;
  EXPECT_THROW(fg::fit_envelope_proxy(s.points, s.normals, labels, fo), std::invalid_argument);
}
}  // namespace

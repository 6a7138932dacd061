// whole_body_rows.hpp: a body row's psi2 against finite differences of the barrier along the
// motion of its (link-fixed) point (--body-sliding off) and of the barrier's minimum over the
// moving axis (on, the default), the whole-body check against an unpruned scan, culling, and
// offset_superellipsoid (barrier.hpp) against sampled neighbourhoods.
#include "safety/whole_body_rows.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <random>

#include "safety/segment_sigma.hpp"

namespace {

fg::SuperEllipsoid plate(const Eigen::Vector3d& c, double n) {
  fg::SuperEllipsoid se;
  se.center = c;
  se.semi_axes = Eigen::Vector3d(0.05, 0.04, 0.003);
  se.exponent = n;
  return se;
}

// The whole-body rows for one super-ellipsoid at the frames fr, under a random joint motion:
// dq, ddq0 and the decision u drawn from N in that order, Bq = Random * 0.5 (ddq = ddq0 + Bq u);
// every pair gets a row (cull distance 1 m), tip clearance 0 (no tool-end skipping).
struct RowTrial {
  std::vector<fg::SuperEllipsoid> env;
  fg::WholeBodyOptions wo;
  fg::WholeBodyRows wb;
  fg::Vector7d dq, ddq0, u, ddq;
  fg::BarrierOptions bo;
  fg::ConstraintRows rows;
  RowTrial(const fg::SuperEllipsoid& se, bool sliding, const fg::FrankaFrames& fr, std::mt19937_64& rng,
           std::normal_distribution<double>& N)
      : env{se}, wo(options(sliding)), wb(env, wo, 0.0) {
    for (int i = 0; i < 7; ++i) {
      dq[i] = 0.3 * N(rng);
      ddq0[i] = N(rng);
      u[i] = N(rng);
    }
    const fg::Matrix7d Bq = fg::Matrix7d::Random() * 0.5;
    fg::BarrierRowBuilder<7> builder(wb.pairs(), 0.0, 0.0);
    builder.begin_step();
    wb.append_rows(fr, dq, ddq0, Bq, bo, builder, 0, rows);
    ddq = ddq0 + Bq * u;
  }
  static fg::WholeBodyOptions options(bool sliding) {
    fg::WholeBodyOptions o;
    o.cull_distance = 1.0;
    o.sliding_correction = sliding;
    return o;
  }
  // psi2 of the barrier h along q(s) = q_ready + s dq + s^2 ddq / 2, by central differences at
  // s = 0; NaN where h(0) <= 0 (outside the radial form's domain of use).
  double psi2(const std::function<double(double)>& h) const {
    const double e = 1e-4, h0 = h(0), hp = h(e), hm = h(-e);
    if (h0 <= 0.0) return std::nan("");
    const double hd = (hp - hm) / (2 * e), hdd = (hp - 2 * h0 + hm) / (e * e);
    return hdd + (bo.alpha1 + bo.alpha2) * hd + bo.alpha1 * bo.alpha2 * h0;
  }
};

TEST(WholeBodyRows, RowIsPsi2OfTheLinkPoint) {
  const fg::FrankaModel model = fg::make_franka_model();
  std::mt19937_64 rng(13);
  std::normal_distribution<double> N(0.0, 1.0);
  fg::FrankaFrames fr, fe;
  fg::franka_frames(model, model.q_ready, fr);
  const Eigen::Vector3d tip = fr.point(8, Eigen::Vector3d(0, 0, 0.1));
  int checked = 0;
  for (int t = 0; t < 30; ++t) {
    // A plate beside the tool shaft, so that the tool's row is interior or at the flange end.
    // thin axis along x, 2-5 cm beside the shaft: outside every grown set
    fg::SuperEllipsoid se = plate(tip + Eigen::Vector3d(0.02 + 0.03 * std::abs(N(rng)) / 2, 0.01 * N(rng), 0.05), 2.0 + t % 3);
    se.rotation << 0, 0, 1, 0, 1, 0, -1, 0, 0;
    const RowTrial tr(se, false, fr, rng, N);
    for (std::size_t r = 0; r < tr.rows.size(); ++r) {
      const int k = tr.rows.index[r], c = k / tr.wb.superellipsoids();
      const fg::BodyCapsule& cap = tr.wb.capsules()[c];
      const fg::SuperEllipsoid& set = tr.wb.barrier_set(k);
      const fg::SegmentSigma ss = fg::segment_min_sigma(set, fr.point(cap.frame, cap.a), fr.point(cap.frame, cap.b));
      const Eigen::Vector3d local = fr.R[cap.frame].transpose() * (ss.p - fr.o[cap.frame]);
      auto h = [&](double s) {  // the radial barrier at the link-fixed point along q(s)
        fg::franka_frames(model, model.q_ready + s * tr.dq + 0.5 * s * s * tr.ddq, fe);
        return set.radial(fe.point(cap.frame, local));
      };
      const double psi2 = tr.psi2(h);
      if (std::isnan(psi2)) continue;  // only outside (the radial form's domain of use)
      EXPECT_NEAR(tr.rows.a[r].dot(tr.u) - tr.rows.b[r], psi2, 1e-4 * (1 + std::abs(psi2))) << cap.name << " t " << t;
      ++checked;
    }
  }
  EXPECT_GT(checked, 20);
}

// The default rows follow the closest point as it slides: psi2 of h_min(t) = min over the axis
// of the radial barrier, the axis moved by q(t) (finite differences of the minimum itself), on
// ellipsoids (n = 1: curved everywhere, so the minimiser stays inside the axis over tau).
TEST(WholeBodyRows, SlidingRowIsPsi2OfTheMinimumOverTheAxis) {
  const fg::FrankaModel model = fg::make_franka_model();
  std::mt19937_64 rng(29);
  std::normal_distribution<double> N(0.0, 1.0);
  fg::FrankaFrames fr, fe;
  fg::franka_frames(model, model.q_ready, fr);
  const Eigen::Vector3d tip = fr.point(8, Eigen::Vector3d(0, 0, 0.1));
  int interior = 0;
  for (int t = 0; t < 30; ++t) {
    fg::SuperEllipsoid se = plate(tip + Eigen::Vector3d(0.02 + 0.03 * std::abs(N(rng)) / 2, 0.01 * N(rng), 0.05), 1.0);
    se.semi_axes = Eigen::Vector3d(0.05, 0.04, 0.01 + 0.01 * (t % 3));
    se.rotation << 0, 0, 1, 0, 1, 0, -1, 0, 0;
    const RowTrial tr(se, true, fr, rng, N);
    for (std::size_t r = 0; r < tr.rows.size(); ++r) {
      const int k = tr.rows.index[r], c = k / tr.wb.superellipsoids();
      const fg::BodyCapsule& cap = tr.wb.capsules()[c];
      const fg::SuperEllipsoid& set = tr.wb.barrier_set(k);
      const fg::SegmentSigma s0 = fg::segment_min_sigma(set, fr.point(cap.frame, cap.a), fr.point(cap.frame, cap.b));
      if (!(s0.s > 1e-3 && s0.s < 1.0 - 1e-3)) continue;  // an end: the link-point test above
      auto h = [&](double s) {  // min over the moved axis
        fg::franka_frames(model, model.q_ready + s * tr.dq + 0.5 * s * s * tr.ddq, fe);
        const fg::SegmentSigma m =
            fg::segment_min_sigma(set, fe.point(cap.frame, cap.a), fe.point(cap.frame, cap.b), 1e-13);
        return set.radial(m.p);
      };
      const double psi2 = tr.psi2(h);
      if (std::isnan(psi2)) continue;
      EXPECT_NEAR(tr.rows.a[r].dot(tr.u) - tr.rows.b[r], psi2, 1e-3 * (1 + std::abs(psi2))) << cap.name << " t " << t;
      ++interior;
    }
  }
  EXPECT_GT(interior, 10);
}

// sliding_term: hst^2 / hss while the minimiser stays on the axis over tau, the axis's end bound
// where it would leave it (hss -> 0), never negative, 0 without sliding.
TEST(WholeBodyRows, SlidingTermIsExactInsideAndBoundedAtTheEnds) {
  const double tau = 1.0 / 30.0;
  EXPECT_DOUBLE_EQ(fg::sliding_term(2.0, 0.3, 0.5, tau), 0.3 * 0.3 / 2.0);   // x = -0.005: inside
  EXPECT_DOUBLE_EQ(fg::sliding_term(2.0, -0.3, 0.5, tau), 0.3 * 0.3 / 2.0);
  EXPECT_EQ(fg::sliding_term(2.0, 0.0, 0.5, tau), 0.0);
  for (double hss : {1e-30, 0.0, 1e-3, 0.1}) {
    for (double s : {0.01, 0.3, 0.99}) {
      for (double hst : {-50.0, -0.5, 0.5, 50.0}) {
        const double c = fg::sliding_term(hss, hst, s, tau);
        const double room = hst > 0 ? s : 1.0 - s;  // how far the minimiser can go
        EXPECT_GE(c, 0.0);
        EXPECT_LE(c, 2.0 * std::abs(hst) * room / tau * (1 + 1e-12)) << hss << " " << s << " " << hst;
        if (hss > 0 && std::abs(hst) * tau / hss < room) {
          EXPECT_NEAR(c, hst * hst / hss, 1e-9 * c);
        }
      }
    }
  }
}

TEST(WholeBodyRows, CheckMatchesAnUnprunedScanAndCullingDropsFarPairs) {
  const fg::FrankaModel model = fg::make_franka_model();
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  fg::FrankaFrames fr;
  for (int t = 0; t < 40; ++t) {
    fg::Vector7d q = model.q_ready;
    for (int i = 0; i < 7; ++i) q[i] += 0.3 * U(rng);
    fg::franka_frames(model, q, fr);
    std::vector<fg::SuperEllipsoid> env;
    for (int i = 0; i < 3; ++i) env.push_back(plate(Eigen::Vector3d(0.5 + 0.2 * U(rng), 0.2 * U(rng), 0.35 + 0.2 * U(rng)), 2 + i));
    const fg::WholeBodyRows wb(env, fg::WholeBodyOptions{}, 0.004);
    const fg::BodyCheck c = wb.check(fr);
    double scan = 1e300;
    for (int k = 0; k < wb.pairs(); ++k) {
      const fg::BodyCapsule& cap = wb.capsules()[k / wb.superellipsoids()];
      scan = std::min(scan, fg::segment_min_sigma(wb.barrier_set(k), fr.point(cap.frame, cap.a), fr.point(cap.frame, cap.b)).sigma);
    }
    EXPECT_NEAR(c.h_min, scan, 1e-12 * (1 + std::abs(scan))) << t;
    EXPECT_EQ(c.inside, scan < -1e-9) << t;
  }
  // Far away: no rows at all.
  fg::franka_frames(model, model.q_ready, fr);
  fg::WholeBodyRows far({plate(Eigen::Vector3d(3, 3, 3), 2)}, fg::WholeBodyOptions{}, 0.004);
  fg::ConstraintRows rows;
  fg::BarrierRowBuilder<7> builder(far.pairs(), 0.2, 2.0);
  builder.begin_step();
  far.append_rows(fr, fg::Vector7d::Zero(), fg::Vector7d::Zero(), fg::Matrix7d::Identity(), fg::BarrierOptions{}, builder, 0,
                  rows);
  EXPECT_EQ(rows.size(), 0u);
  EXPECT_EQ(far.late_rows(), 0);
}

// The worst points of the neighbourhood: every point of a dense parametric grid of the surface,
// moved 0.999 c along its outward normal and along each signed axis (where the mixed growth's
// bound is tightest), on thin plates and round bodies, n from 1 to 6, c from 0.1 mm to 6 cm.
TEST(WholeBodyRows, OffsetSuperellipsoidHoldsTheNeighbourhoodAtItsWorstPoints) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  long points = 0;
  for (int t = 0; t < 120; ++t) {
    fg::SuperEllipsoid se;
    se.rotation = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    se.center = Eigen::Vector3d(U(rng), U(rng), U(rng));
    se.semi_axes = t % 3 ? Eigen::Vector3d(0.02 + 0.08 * U(rng), 0.02 + 0.08 * U(rng), 0.001 + 0.01 * U(rng))
                         : Eigen::Vector3d(0.01 + 0.05 * U(rng), 0.01 + 0.05 * U(rng), 0.01 + 0.05 * U(rng));
    se.exponent = 1.0 + 5.0 * U(rng);
    const double c = std::pow(10.0, -4.0 + 2.8 * U(rng));
    const fg::SuperEllipsoid grown = fg::offset_superellipsoid(se, c);
    auto pw = [&](double x) { return (x < 0 ? -1.0 : 1.0) * std::pow(std::abs(x), 1.0 / se.exponent); };
    for (int i = 0; i <= 24; ++i) {
      const double eta = -M_PI / 2 + M_PI * i / 24;
      for (int j = 0; j < 48; ++j) {
        const double om = 2 * M_PI * j / 48;
        const Eigen::Vector3d q(se.semi_axes[0] * pw(std::cos(eta)) * pw(std::cos(om)),
                                se.semi_axes[1] * pw(std::cos(eta)) * pw(std::sin(om)), se.semi_axes[2] * pw(std::sin(eta)));
        const Eigen::Vector3d y = se.center + se.rotation * q;
        const Eigen::Vector3d g = se.gradient(y);
        std::vector<Eigen::Vector3d> dirs;
        if (g.norm() > 0) dirs.push_back(g.normalized());
        for (int a = 0; a < 3; ++a) {
          dirs.push_back(se.rotation.col(a));
          dirs.push_back(-se.rotation.col(a));
        }
        for (const Eigen::Vector3d& d : dirs) {
          const Eigen::Vector3d p = y + 0.999 * c * d;
          if (!(grown.sigma(p) < 0.0)) ADD_FAILURE() << "t " << t << " c " << c << " n " << se.exponent;
          ++points;
        }
      }
    }
  }
  EXPECT_GT(points, 120L * 25 * 48 * 6);
}

TEST(WholeBodyRows, OffsetSuperellipsoidHoldsTheNeighbourhood) {
  std::mt19937_64 rng(19);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int points = 0;
  for (int t = 0; t < 200; ++t) {
    fg::SuperEllipsoid se;
    se.rotation = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    se.semi_axes = Eigen::Vector3d(0.02 + 0.06 * U(rng), 0.02 + 0.06 * U(rng), 0.002 + 0.01 * U(rng));
    se.exponent = 1.0 + 3.0 * U(rng);
    const double r = t % 2 ? 0.004 : 0.06 * U(rng);
    const fg::SuperEllipsoid grown = fg::offset_superellipsoid(se, r);
    for (int i = 0; i < 200; ++i) {  // surface point + offset shorter than r: inside the grown set
      const Eigen::Vector3d d = Eigen::Vector3d::Random().normalized();
      const Eigen::Vector3d s = se.center + d / std::pow(se.level(se.center + d) , 1.0 / (2 * se.exponent));
      const Eigen::Vector3d p = s + 0.999 * r * U(rng) * Eigen::Vector3d::Random().normalized();
      EXPECT_LT(grown.sigma(p), 0.0) << t;
      ++points;
    }
    EXPECT_LE(grown.semi_axes.prod(), fg::clearance_superellipsoid(se, r).semi_axes.prod() * (1 + 1e-15));
  }
  EXPECT_EQ(points, 40000);
  EXPECT_EQ(fg::offset_superellipsoid(fg::SuperEllipsoid{}, 0.0).semi_axes, Eigen::Vector3d::Ones());
}

}  // namespace

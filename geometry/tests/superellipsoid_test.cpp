// Oracles for the super-ellipsoid: finite differences for gradient and Hessian, Monte Carlo
// for the closed-form volume, brute force over the surface for the support function.
#include "geometry/superellipsoid.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

namespace {

double uniform(std::mt19937_64& g) { return double(g() >> 11) * 0x1.0p-53; }

fg::SuperEllipsoid random_se(std::mt19937_64& g) {
  fg::SuperEllipsoid s;
  s.center = Eigen::Vector3d(uniform(g), uniform(g), uniform(g)) - Eigen::Vector3d::Constant(0.5);
  Eigen::Quaterniond q(uniform(g) - 0.5, uniform(g) - 0.5, uniform(g) - 0.5, uniform(g) - 0.5);
  s.rotation = q.normalized().toRotationMatrix();
  s.semi_axes = Eigen::Vector3d(0.05 + uniform(g), 0.05 + uniform(g), 0.05 + 0.2 * uniform(g));
  s.exponent = 1.0 + 3.0 * uniform(g);
  return s;
}

TEST(SuperEllipsoid, SigmaSignAndSurface) {
  fg::SuperEllipsoid s;
  s.semi_axes = {0.3, 0.2, 0.1};
  s.exponent = 2.0;
  EXPECT_DOUBLE_EQ(s.sigma(Eigen::Vector3d::Zero()), -1.0);
  EXPECT_NEAR(s.sigma({0.3, 0, 0}), 0.0, 1e-15);
  EXPECT_NEAR(s.sigma({0, -0.2, 0}), 0.0, 1e-15);
  EXPECT_LT(s.sigma({0.2, 0.15, 0.05}), 0.0);   // 0.198 + 0.316 + 0.0625 < 1
  EXPECT_GT(s.sigma({0.25, 0.18, 0.05}), 0.0);  // 0.482 + 0.656 + 0.0625 > 1
  EXPECT_NEAR(s.radial({0.6, 0, 0}), 1.0, 1e-15);
}

TEST(SuperEllipsoid, GradientAndHessianMatchFiniteDifferences) {
  std::mt19937_64 g(7);
  for (int trial = 0; trial < 300; ++trial) {
    const fg::SuperEllipsoid s = random_se(g);
    const Eigen::Vector3d p = s.center + Eigen::Vector3d(uniform(g) - 0.5, uniform(g) - 0.5, uniform(g) - 0.5);
    const double h = 1e-6;
    Eigen::Vector3d fd;
    Eigen::Matrix3d fdh;
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(j);
      fd[j] = (s.sigma(p + e) - s.sigma(p - e)) / (2 * h);
      fdh.col(j) = (s.gradient(p + e) - s.gradient(p - e)) / (2 * h);
    }
    const Eigen::Vector3d gr = s.gradient(p);
    EXPECT_LT((gr - fd).norm(), 1e-5 * (1.0 + gr.norm())) << "trial " << trial;
    const Eigen::Matrix3d H = s.hessian(p);
    EXPECT_LT((H - fdh).norm(), 1e-4 * (1.0 + H.norm())) << "trial " << trial;
    EXPECT_LT((H - H.transpose()).norm(), 1e-12 * (1.0 + H.norm()));
    // Radial gradient by the chain rule, checked by differences too.
    Eigen::Vector3d fdr;
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(j);
      fdr[j] = (s.radial(p + e) - s.radial(p - e)) / (2 * h);
    }
    EXPECT_LT((s.radial_gradient(p) - fdr).norm(), 1e-5 * (1.0 + fdr.norm()));
    // radial_derivatives: the value and gradient as radial()/radial_gradient(), the Hessian
    // against differences of radial_gradient.
    double r;
    Eigen::Vector3d rg;
    Eigen::Matrix3d rH, fdrh;
    s.radial_derivatives(p, r, rg, rH);
    EXPECT_NEAR(r, s.radial(p), 1e-14 * (1.0 + std::abs(r)));
    EXPECT_LT((rg - s.radial_gradient(p)).norm(), 1e-12 * (1.0 + rg.norm()));
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(j);
      fdrh.col(j) = (s.radial_gradient(p + e) - s.radial_gradient(p - e)) / (2 * h);
    }
    EXPECT_LT((rH - fdrh).norm(), 1e-4 * (1.0 + rH.norm())) << "trial " << trial;
    // sigma_derivatives against sigma(), gradient() and hessian() (each with its own powers),
    // and the radial Hessian against the chain rule on those.
    double sh;
    Eigen::Vector3d sg;
    Eigen::Matrix3d sH;
    s.sigma_derivatives(p, sh, sg, sH);
    EXPECT_NEAR(sh, s.sigma(p), 1e-13 * (1.0 + std::abs(sh)));
    EXPECT_LT((sg - gr).norm(), 1e-13 * (1.0 + gr.norm()));
    EXPECT_LT((sH - H).norm(), 1e-13 * (1.0 + H.norm()));
    const double l = s.level(p), en = 1.0 / (2.0 * s.exponent);
    const Eigen::Matrix3d chain = en * std::pow(l, en - 1.0) * H + en * (en - 1.0) * std::pow(l, en - 2.0) * gr * gr.transpose();
    EXPECT_LT((rH - chain).norm(), 1e-12 * (1.0 + chain.norm())) << "trial " << trial;
  }
}

TEST(SuperEllipsoid, ClosedFormVolumeMatchesMonteCarlo) {
  std::mt19937_64 g(11);
  for (double n : {1.0, 1.5, 2.0, 4.0}) {
    fg::SuperEllipsoid s;
    s.semi_axes = {0.4, 0.25, 0.1};
    s.exponent = n;
    const int N = 400000;
    int inside = 0;
    for (int i = 0; i < N; ++i) {
      const Eigen::Vector3d p((2 * uniform(g) - 1) * 0.4, (2 * uniform(g) - 1) * 0.25, (2 * uniform(g) - 1) * 0.1);
      inside += s.sigma(p) <= 0;
    }
    const double box = 8 * 0.4 * 0.25 * 0.1;
    const double mc = box * inside / N;
    const double se = box * std::sqrt(double(inside) / N * (1 - double(inside) / N) / N);
    EXPECT_NEAR(s.volume(), mc, 5 * se) << "n = " << n;
  }
  // n = 1 is the ellipsoid 4/3 pi abc.
  EXPECT_NEAR(fg::superellipsoid_volume(1, 2, 3, 1), 4.0 / 3.0 * M_PI * 6, 1e-12);
}

TEST(SuperEllipsoid, SupportFunctionIsTheMaximumOverTheSurface) {
  std::mt19937_64 g(3);
  for (int trial = 0; trial < 50; ++trial) {
    const fg::SuperEllipsoid s = random_se(g);
    Eigen::Vector3d d(uniform(g) - 0.5, uniform(g) - 0.5, uniform(g) - 0.5);
    d.normalize();
    const Eigen::Vector3d sp = s.support_point(d);
    EXPECT_NEAR(s.sigma(sp), 0.0, 1e-9);
    EXPECT_NEAR(d.dot(sp), s.support(d), 1e-12);
    // Brute force: radially project many directions onto the surface.
    double best = -1e300;
    for (int i = 0; i < 20000; ++i) {
      Eigen::Vector3d u(uniform(g) - 0.5, uniform(g) - 0.5, uniform(g) - 0.5);
      const double l = std::pow(s.level(s.center + s.rotation * u), 1.0 / (2 * s.exponent));
      best = std::max(best, d.dot(s.center + s.rotation * (u / l)));
    }
    EXPECT_GE(s.support(d) + 1e-12, best);
    EXPECT_LT(s.support(d) - best, 0.02 * s.semi_axes.maxCoeff());
  }
}

TEST(SuperEllipsoid, AabbContainsSurfaceAndIsTight) {
  std::mt19937_64 g(5);
  const fg::SuperEllipsoid s = random_se(g);
  Eigen::Vector3d lo, hi;
  s.aabb(lo, hi);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(s.sigma(s.support_point(Eigen::Vector3d::Unit(j))), 0.0, 1e-9);
    EXPECT_NEAR(s.support_point(Eigen::Vector3d::Unit(j))[j], hi[j], 1e-12);
    EXPECT_NEAR(s.support_point(-Eigen::Vector3d::Unit(j))[j], lo[j], 1e-12);
  }
}

TEST(SuperEllipsoid, EnlargedGrowsShortestByHalfOthersByFifth) {
  fg::SuperEllipsoid s;
  s.semi_axes = {0.04, 0.02, 0.004};
  const fg::SuperEllipsoid j = s.enlarged(0.5, 0.2);  // section IV.A
  EXPECT_DOUBLE_EQ(j.semi_axes[0], 0.048);
  EXPECT_DOUBLE_EQ(j.semi_axes[1], 0.024);
  EXPECT_DOUBLE_EQ(j.semi_axes[2], 0.006);
  EXPECT_EQ(s.shortest_axis(), 2);
}

TEST(SuperEllipsoid, ValidateRejectsBadParameters) {
  fg::SuperEllipsoid s;
  s.semi_axes = {1, 0, 1};
  EXPECT_THROW(s.validate(), std::invalid_argument);
  s.semi_axes = {1, 1, 1};
  s.exponent = 0.7;
  EXPECT_THROW(s.validate(), std::invalid_argument);
  s.exponent = 1;
  s.rotation(0, 0) = -1;  // reflection
  EXPECT_THROW(s.validate(), std::invalid_argument);
}


}  // namespace

// Oracle: dense ray marching on sigma (SuperEllipsoid::sigma, independent of the intersector's
// code path) with bisection refinement of each sign change.
#include "geometry/ray_superellipsoid.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

namespace {

fg::SuperEllipsoid random_body(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-1.0, 1.0), S(0.004, 0.08);
  const double exps[] = {1.0, 1.25, 1.5, 2.0, 2.7, 3.0, 5.0};
  fg::SuperEllipsoid s;
  s.center = Eigen::Vector3d(U(rng), U(rng), U(rng)) * 0.3;
  s.rotation = Eigen::Quaterniond(U(rng), U(rng), U(rng), U(rng)).normalized().toRotationMatrix();
  s.semi_axes = Eigen::Vector3d(S(rng), S(rng), S(rng));
  s.exponent = exps[rng() % 7];
  return s;
}

// Sign changes of sigma along p(t) = o + t d (d unit) for t in [t0, t1], refined by bisection.
std::vector<double> march(const fg::SuperEllipsoid& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                          double t0, double t1, int steps) {
  std::vector<double> roots;
  auto g = [&](double t) { return s.sigma(o + t * d); };
  double prev_t = t0, prev = g(t0);
  for (int i = 1; i <= steps; ++i) {
    const double t = t0 + (t1 - t0) * i / steps;
    const double cur = g(t);
    if ((prev <= 0) != (cur <= 0)) {
      double lo = prev_t, hi = t;
      for (int k = 0; k < 80; ++k) {
        const double mid = 0.5 * (lo + hi);
        if ((g(mid) <= 0) == (prev <= 0))
          lo = mid;
        else
          hi = mid;
      }
      roots.push_back(0.5 * (lo + hi));
    }
    prev = cur;
    prev_t = t;
  }
  return roots;
}

void compare(const fg::SuperEllipsoid& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d, int& hits) {
  const double R = s.semi_axes.maxCoeff();
  const double dc = (s.center - o).dot(d);
  const double t0 = dc - 2.0 * R, t1 = dc + 2.0 * R;
  const auto roots = march(s, o, d, t0, t1, 200000);
  const fg::RayInterval r = fg::intersect_ray_superellipsoid(s, o, d);
  ASSERT_TRUE(roots.size() == 0 || roots.size() == 2) << roots.size();
  if (roots.empty()) {
    // A miss, or a chord shorter than the marching step (4R / 2e5).
    if (r.hit) {
      EXPECT_LT(r.t_exit - r.t_enter, 4.0 * R / 200000 * 2);
    }
    return;
  }
  ASSERT_TRUE(r.hit) << "exponent " << s.exponent;
  ++hits;
  EXPECT_NEAR(r.t_enter, roots[0], 1e-9) << "exponent " << s.exponent;
  EXPECT_NEAR(r.t_exit, roots[1], 1e-9) << "exponent " << s.exponent;
}

TEST(RaySuperEllipsoid, RandomRaysMatchMarching) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int hits = 0;
  for (int k = 0; k < 300; ++k) {
    const fg::SuperEllipsoid s = random_body(rng);
    const double R = s.semi_axes.maxCoeff();
    const Eigen::Vector3d o = s.center + Eigen::Vector3d(U(rng), U(rng), U(rng)) * 4 * R;
    const Eigen::Vector3d target = s.center + Eigen::Vector3d(U(rng), U(rng), U(rng)) * R;
    compare(s, o, (target - o).normalized(), hits);
  }
  EXPECT_GT(hits, 100);
}

TEST(RaySuperEllipsoid, GrazingRaysMatchMarching) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int hits = 0, misses = 0;
  for (int k = 0; k < 300; ++k) {
    const fg::SuperEllipsoid s = random_body(rng);
    const double R = s.semi_axes.maxCoeff();
    // A surface point (radial map) and a tangent direction there.
    const Eigen::Vector3d v = Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized();
    const Eigen::Vector3d dir_w = s.rotation * v;
    const fg::RayInterval c = fg::intersect_ray_superellipsoid(s, s.center, dir_w);
    ASSERT_TRUE(c.hit);
    const Eigen::Vector3d p = s.center + c.t_exit * dir_w;
    ASSERT_NEAR(s.sigma(p), 0.0, 1e-9);
    const Eigen::Vector3d nrm = s.gradient(p).normalized();
    Eigen::Vector3d tan = nrm.cross(Eigen::Vector3d(U(rng), U(rng), U(rng))).normalized();
    const double off = (k % 2 ? 1.0 : -1.0) * 1e-5 * R;  // just inside or just outside
    const Eigen::Vector3d o = p + off * nrm - 3.0 * R * tan;
    const fg::RayInterval r = fg::intersect_ray_superellipsoid(s, o, tan);
    if (off > 0) {
      // Outside the tangent plane of a convex body: the line cannot enter.
      EXPECT_FALSE(r.hit && r.t_exit - r.t_enter > 1e-12) << r.t_enter << " " << r.t_exit;
      ++misses;
    } else {
      compare(s, o, tan, hits);
    }
  }
  EXPECT_GT(hits, 100);
  EXPECT_EQ(misses, 150);
}

TEST(RaySuperEllipsoid, AxisRaysClosedForm) {
  fg::SuperEllipsoid s;
  s.semi_axes = {0.3, 0.2, 0.1};
  for (double n : {1.0, 2.0, 3.5}) {
    s.exponent = n;
    const auto r = fg::intersect_ray_superellipsoid(s, Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(2, 0, 0));
    ASSERT_TRUE(r.hit);
    EXPECT_NEAR(r.t_enter, 0.35, 1e-14);
    EXPECT_NEAR(r.t_exit, 0.65, 1e-14);
    // Parallel to an axis outside the slab: miss.
    EXPECT_FALSE(fg::intersect_ray_superellipsoid(s, Eigen::Vector3d(-1, 0.21, 0), Eigen::Vector3d(1, 0, 0)).hit);
  }
}

TEST(RaySuperEllipsoid, ZeroDirectionRejected) {
  EXPECT_THROW(fg::intersect_ray_superellipsoid(fg::SuperEllipsoid{}, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()),
               std::invalid_argument);
}

}  // namespace

#include "safety/random_scene.hpp"

#include <Eigen/Geometry>
#include <random>

namespace fg {

RandomScene random_scene(std::uint64_t seed, const RandomSceneOptions& opt) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> N(0.0, 1.0);
  RandomScene sc;
  const int k = 1 + static_cast<int>(U(g) * opt.max_superellipsoids) % opt.max_superellipsoids;
  for (int i = 0; i < k; ++i) {
    SuperEllipsoid se;
    se.center = opt.center + opt.spread * Eigen::Vector3d(2 * U(g) - 1, 2 * U(g) - 1, 2 * U(g) - 1);
    se.exponent = 1.0 + 2.0 * U(g);
    se.semi_axes = Eigen::Vector3d(0.01 + 0.04 * U(g), 0.01 + 0.04 * U(g), 0.003 + 0.007 * U(g));
    Eigen::Quaterniond q(N(g), N(g), N(g), N(g));
    se.rotation = q.normalized().toRotationMatrix();
    sc.envelope.push_back(se);
  }
  const SuperEllipsoid& target = sc.envelope[static_cast<std::size_t>(U(g) * k) % k];
  for (int attempt = 0;; ++attempt) {
    Eigen::Vector3d d;
    if (U(g) < 0.5)
      d = (target.rotation.col(2) + 0.3 * Eigen::Vector3d(N(g), N(g), N(g))).normalized();
    else
      d = Eigen::Vector3d(N(g), N(g), N(g)).normalized();
    const Eigen::Vector3d through = target.center + 0.5 * target.semi_axes.minCoeff() * Eigen::Vector3d(N(g), N(g), N(g));
    const Eigen::Vector3d a = through - 0.5 * opt.length * d, b = through + 0.5 * opt.length * d;
    bool ok = true;
    for (const auto& se : sc.envelope) ok = ok && se.enlarged(0.5, 0.2).sigma(a) > 0.05;
    if (!ok && attempt < 100) continue;
    const double speed = 0.05 + 0.25 * U(g);
    const double T = opt.length / speed;
    const int n = static_cast<int>(T * 100.0);
    for (int j = 0; j <= n; ++j) {
      const double u = static_cast<double>(j) / n;
      const Eigen::Vector3d p = a + u * (b - a);
      sc.reference.t.push_back(u * T);
      sc.reference.x.push_back(p.x());
      sc.reference.y.push_back(p.y());
      sc.reference.z.push_back(p.z());
    }
    if (!ok) {  // no clear start found: move the start far out along -d
      const Eigen::Vector3d far = a - 0.5 * d;
      sc.reference.x[0] = far.x();
      sc.reference.y[0] = far.y();
      sc.reference.z[0] = far.z();
      sc.reference.t[0] = -0.5 / speed;
    }
    return sc;
  }
}

}  // namespace fg

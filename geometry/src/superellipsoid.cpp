#include "geometry/superellipsoid.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>


namespace fg {

double superellipsoid_volume(double a, double b, double c, double n) {
  const double e = 1.0 / (2.0 * n);
  const double g = std::tgamma(1.0 + e);
  return 8.0 * a * b * c * g * g * g / std::tgamma(1.0 + 3.0 * e);
}

double SuperEllipsoid::level(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d q = local(p);
  const double two_n = 2.0 * exponent;
  double s = 0.0;
  for (int i = 0; i < 3; ++i) s += std::pow(std::abs(q[i] / semi_axes[i]), two_n);
  return s;
}

Eigen::Vector3d SuperEllipsoid::gradient(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d q = local(p);
  const double two_n = 2.0 * exponent;
  Eigen::Vector3d gq;
  for (int i = 0; i < 3; ++i) {
    const double u = q[i] / semi_axes[i];
    // d/dq |u|^(2n) = 2n |u|^(2n-1) sign(u) / s
    gq[i] = two_n * std::pow(std::abs(u), two_n - 1.0) * (u < 0 ? -1.0 : 1.0) / semi_axes[i];
    if (u == 0.0) gq[i] = 0.0;
  }
  return rotation * gq;
}

Eigen::Matrix3d SuperEllipsoid::hessian(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d q = local(p);
  const double two_n = 2.0 * exponent;
  Eigen::Vector3d hq;
  for (int i = 0; i < 3; ++i) {
    const double u = std::abs(q[i] / semi_axes[i]);
    // n = 1: constant 2/s^2; n > 1: 2n(2n-1)|u|^(2n-2)/s^2 (0 at u = 0).
    hq[i] = (exponent == 1.0 ? 2.0 : two_n * (two_n - 1.0) * std::pow(u, two_n - 2.0)) /
            (semi_axes[i] * semi_axes[i]);
  }
  return rotation * hq.asDiagonal() * rotation.transpose();
}

double SuperEllipsoid::radial(const Eigen::Vector3d& p) const {
  return std::pow(level(p), 1.0 / (2.0 * exponent)) - 1.0;
}

Eigen::Vector3d SuperEllipsoid::radial_gradient(const Eigen::Vector3d& p) const {
  const double l = level(p);
  if (l <= 0.0) return Eigen::Vector3d::Zero();
  const double e = 1.0 / (2.0 * exponent);
  return e * std::pow(l, e - 1.0) * gradient(p);
}

namespace {
// The level l = sigma + 1, its gradient and Hessian with one power per axis, w = |u|^(2n-2)
// (u = q / s): |u|^(2n) = w u^2, the gradient's 2n |u|^(2n-1) sign(u) / s = 2n w u / s, the
// Hessian's 2n (2n-1) w / s^2 (as level(), gradient() and hessian(), to rounding). l itself,
// not sigma: near the centre sigma + 1 would lose l's digits.
double level_derivatives(const SuperEllipsoid& se, const Eigen::Vector3d& p, Eigen::Vector3d& g, Eigen::Matrix3d& H) {
  const Eigen::Vector3d q = se.local(p);
  const double two_n = 2.0 * se.exponent;
  double l = 0.0;
  Eigen::Vector3d gq, hq;
  for (int i = 0; i < 3; ++i) {
    const double s = se.semi_axes[i], u = q[i] / s;
    const double w = se.exponent == 1.0 ? 1.0 : std::pow(std::abs(u), two_n - 2.0);
    l += w * u * u;
    gq[i] = two_n * w * u / s;
    hq[i] = two_n * (two_n - 1.0) * w / (s * s);
  }
  g = se.rotation * gq;
  H = se.rotation * hq.asDiagonal() * se.rotation.transpose();
  return l;
}
}  // namespace

void SuperEllipsoid::sigma_derivatives(const Eigen::Vector3d& p, double& h, Eigen::Vector3d& g,
                                       Eigen::Matrix3d& H) const {
  h = level_derivatives(*this, p, g, H) - 1.0;
}

void SuperEllipsoid::radial_derivatives(const Eigen::Vector3d& p, double& r, Eigen::Vector3d& g,
                                        Eigen::Matrix3d& H) const {
  const double l = level_derivatives(*this, p, g, H);
  const double e = 1.0 / (2.0 * exponent);
  const double ll = std::max(l, 1e-300);
  const double le = std::pow(ll, e);  // l^e; then l^(e-1) = l^e / l, l^(e-2) = l^e / l^2
  const double c1 = e * le / ll;
  const double c2 = c1 * (e - 1.0) / ll;
  r = (l > 0.0 ? le : 0.0) - 1.0;
  H = c1 * H + c2 * g * g.transpose();
  g *= c1;
}

double SuperEllipsoid::volume() const {
  return superellipsoid_volume(semi_axes[0], semi_axes[1], semi_axes[2], exponent);
}

// max sum_i w_i y_i over ||y||_{2n} <= 1 with w_i = d'_i s_i: the dual norm ||w||_{p*},
// p* = 2n / (2n - 1), attained at y_i = sign(w_i) |w_i|^(p*-1) / ||w||_{p*}^(p*-1).
Eigen::Vector3d SuperEllipsoid::support_point(const Eigen::Vector3d& d) const {
  const Eigen::Vector3d dl = rotation.transpose() * d;
  const Eigen::Vector3d w = dl.cwiseProduct(semi_axes);
  const double two_n = 2.0 * exponent;
  const double ps = two_n / (two_n - 1.0);
  double norm = 0.0;
  for (int i = 0; i < 3; ++i) norm += std::pow(std::abs(w[i]), ps);
  if (norm <= 0.0) return center;
  norm = std::pow(norm, 1.0 / ps);
  Eigen::Vector3d q;
  for (int i = 0; i < 3; ++i) {
    const double y = std::pow(std::abs(w[i]) / norm, ps - 1.0);
    q[i] = (w[i] < 0 ? -y : y) * semi_axes[i];
  }
  return center + rotation * q;
}

double SuperEllipsoid::support(const Eigen::Vector3d& d) const {
  const Eigen::Vector3d w = (rotation.transpose() * d).cwiseProduct(semi_axes);
  const double two_n = 2.0 * exponent;
  const double ps = two_n / (two_n - 1.0);
  double norm = 0.0;
  for (int i = 0; i < 3; ++i) norm += std::pow(std::abs(w[i]), ps);
  return d.dot(center) + std::pow(norm, 1.0 / ps);
}

void SuperEllipsoid::aabb(Eigen::Vector3d& lo, Eigen::Vector3d& hi) const {
  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(j);
    hi[j] = support(e);
    lo[j] = -support(-e);
  }
}

int SuperEllipsoid::shortest_axis() const {
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (semi_axes[i] < semi_axes[k]) k = i;
  return k;
}

SuperEllipsoid SuperEllipsoid::enlarged(double shortest_gain, double other_gain) const {
  SuperEllipsoid s = *this;
  const int k = shortest_axis();
  for (int i = 0; i < 3; ++i) s.semi_axes[i] *= 1.0 + (i == k ? shortest_gain : other_gain);
  return s;
}

void SuperEllipsoid::validate(double tol) const {
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(semi_axes[i]) || !(semi_axes[i] > 0))
      throw std::invalid_argument("superellipsoid: semi-axis " + std::to_string(i) + " must be > 0");
  if (!std::isfinite(exponent) || exponent < 1.0)
    throw std::invalid_argument("superellipsoid: exponent must be >= 1");
  if (!center.allFinite() || !rotation.allFinite())
    throw std::invalid_argument("superellipsoid: non-finite center or rotation");
  if ((rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > tol ||
      std::abs(rotation.determinant() - 1.0) > tol)
    throw std::invalid_argument("superellipsoid: rotation is not a proper rotation");
}

}  // namespace fg

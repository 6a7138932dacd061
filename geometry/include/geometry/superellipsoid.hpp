// The rotated, scaled super-ellipsoid: the one type every part of the project uses.
//   q = R^T (p - center),  sigma(p) = sum_i |q_i / s_i|^(2n) - 1       (paper eqs. 8, 15, 16)
// negative inside, zero on the surface, positive outside. R's COLUMNS are the local axes
// X~, Y~, Z~ in world coordinates (eq. 12 read as columns, formats/README.md). n >= 1 (n = 1 is an
// ellipsoid); the paper writes n >= 2 below eq. 7, the contract allows any real n >= 1.
#pragma once
#include <Eigen/Core>
#include <vector>

namespace fg {
struct SuperEllipsoid {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();        // metres, base frame
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // columns = local axes
  Eigen::Vector3d semi_axes = Eigen::Vector3d::Ones();     // a, b, c > 0, metres
  double exponent = 1.0;                                   // n

  // Local coordinates q = R^T (p - center).
  Eigen::Vector3d local(const Eigen::Vector3d& p) const { return rotation.transpose() * (p - center); }

  // sum_i |q_i/s_i|^(2n): the "level" (1 on the surface). Homogeneous of degree 2n in q.
  double level(const Eigen::Vector3d& p) const;
  // sigma(p) = level(p) - 1 (eq. 15).
  double sigma(const Eigen::Vector3d& p) const { return level(p) - 1.0; }
  // Gradient of sigma in world coordinates (1/m).
  Eigen::Vector3d gradient(const Eigen::Vector3d& p) const;
  // Hessian of sigma in world coordinates (1/m^2). Symmetric; finite for n >= 1.
  Eigen::Matrix3d hessian(const Eigen::Vector3d& p) const;
  // Radial form (sigma + 1)^(1/(2n)) - 1: the Minkowski-gauge distance, homogeneous of degree 1,
  // so it grows like distance / size. Same zero set and sign as sigma.
  double radial(const Eigen::Vector3d& p) const;
  Eigen::Vector3d radial_gradient(const Eigen::Vector3d& p) const;
  // The radial form's value r, gradient g and Hessian H at p together (one level, gradient and
  // Hessian of sigma): with l = sigma + 1 and e = 1/2n, grad r = e l^(e-1) grad l and
  // Hess r = e l^(e-1) Hess l + e (e-1) l^(e-2) grad l grad l^T (l floored at 1e-300, the
  // centre, where the form is not differentiable). For the barrier rows (libsafety).
  void radial_derivatives(const Eigen::Vector3d& p, double& r, Eigen::Vector3d& g, Eigen::Matrix3d& H) const;
  // sigma, its gradient and Hessian at p together, with one power per axis (the barrier rows'
  // sigma form; radial_derivatives builds on it).
  void sigma_derivatives(const Eigen::Vector3d& p, double& h, Eigen::Vector3d& g, Eigen::Matrix3d& H) const;

  // Closed-form volume 8abc Gamma(1+1/2n)^3 / Gamma(1+3/2n) (m^3).
  double volume() const;
  // Support function h(d) = max over the solid of d . p, and the point attaining it.
  double support(const Eigen::Vector3d& d) const;
  Eigen::Vector3d support_point(const Eigen::Vector3d& d) const;
  // Axis-aligned bounding box (tight: from the support function along +-x, +-y, +-z).
  void aabb(Eigen::Vector3d& lo, Eigen::Vector3d& hi) const;

  // The same super-ellipsoid with semi-axes grown: the shortest by (1 + shortest_gain), the
  // others by (1 + other_gain). Section IV.A's judgment set uses 0.5 and 0.2.
  SuperEllipsoid enlarged(double shortest_gain, double other_gain) const;
  // Index (0, 1, 2) of the shortest semi-axis (lowest index on ties).
  int shortest_axis() const;

  // Throws std::invalid_argument unless semi-axes > 0 and finite, exponent >= 1 and finite,
  // rotation orthonormal with det +1 (tolerance tol).
  void validate(double tol = 1e-6) const;
};

// Closed-form volume for semi-axes a, b, c and exponent n.
double superellipsoid_volume(double a, double b, double c, double n);

}  // namespace fg

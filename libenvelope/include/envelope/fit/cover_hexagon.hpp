// The cover margin that makes cover mode safe by default: a sample p with normal n from a cloud whose
// comment says `fghocbf cover_radius r` stands for the disc of radius r around p in the plane
// orthogonal to n (the sampler guarantees every mesh point lies in such a disc). The regular
// hexagon of circumradius R = r / cos(30 deg) contains that disc, so a convex envelope holding
// the 6 hexagon corners holds the disc, and all discs together hold the mesh.
#pragma once
#include <Eigen/Core>
#include <array>

namespace fg {

// Corners p + R (cos(k 60deg) t1 + sin(k 60deg) t2), k = 0..5, with t1 = normalize(n x e) for the
// world axis e least aligned with n and t2 = n x t1. p metres, n unit, r > 0 metres.
std::array<Eigen::Vector3d, 6> cover_hexagon(const Eigen::Vector3d& p, const Eigen::Vector3d& n, double r);

}  // namespace fg

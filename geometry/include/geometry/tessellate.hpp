// A watertight triangle mesh of a super-ellipsoid's surface, for export (save_mesh: STL, OBJ,
// PLY, glTF) and for triangle-based comparisons (the Embree benchmark, brute-force oracles).
// Construction: an icosahedron subdivided `level` times (20 * 4^level triangles,
// 10 * 4^level + 2 vertices), each unit-sphere vertex scaled by the semi-axes, v = s * v_unit (exact
// for n = 1, even triangles for flat bodies), then mapped radially onto the surface in local
// coordinates, x = v / (sum_i |v_i/s_i|^(2n))^(1/(2n)), then p = center + R x (world frame,
// metres). Guarantees: every vertex lies on the surface (sigma = 0 to rounding); shared
// vertices, closed and consistently oriented with outward normals; being inscribed in a convex
// solid, every triangle lies inside it (an inner approximation).
#pragma once
#include <vector>

#include "geometry/triangle_mesh.hpp"
#include "geometry/superellipsoid.hpp"

namespace fg {

// level: 0..8 (throws std::invalid_argument outside).
TriangleMesh tessellate(const SuperEllipsoid& s, int level);

// All of them in one mesh (one closed shell each, in order).
TriangleMesh tessellate(const std::vector<SuperEllipsoid>& envelope, int level);

// Points on the surface by the superquadric parametrisation of eq. 7 (exponent 1/n): n_eta
// latitudes eta = -pi/2 + pi i / (n_eta - 1) (both poles included) by n_omega longitudes
// omega = -pi + 2 pi j / n_omega, eta-major, world frame. For outlines (libplot's silhouettes);
// denser towards the corners of a flat body than tessellate's radial map. Throws
// std::invalid_argument for n_eta < 2 or n_omega < 1.
std::vector<Eigen::Vector3d> surface_grid(const SuperEllipsoid& s, int n_eta, int n_omega);

}  // namespace fg

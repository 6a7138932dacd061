// A fast stand-in for fit_envelope's optimal mode, used only as the objective of the alpha search
// (alpha_search.hpp; Remark 1 evaluates the objective once per candidate alpha). Per cluster:
// the same enclosure set as fit_envelope (enclosure_sets), its convex-hull vertices, then the
// exact minimum-volume semi-axes (min_volume_axes.hpp) at a few fixed poses, the smallest kept:
//   - centre: the paper's p0 = c0 - (t/2) n0 (eq. 9), n0 the cluster normal (eq. 6, as
//     fit_envelope: mean normal, or the principal axis of sum n n^T when faces cancel it);
//   - rotations: the paper frame (eqs. 10-12) turned about n0 by k (pi/2) / rotations,
//     k = 0..rotations-1, and (pca) the principal axes of the hull vertices;
//   - exponent: n0 = paper_exponent clamped to [1, max_exponent] (optimal mode's start);
// no NLopt polish (that is where the full fit spends its hundreds of solves per cluster).
// Each of these poses is also one the optimal fit evaluates (its first grid about the normal has
// 24 angles k (pi/2)/24, and it tries the PCA axes at the same centre and n0), and the optimal
// fit keeps the best pose it has seen, so at the same clustering
//   proxy total volume >= fit_envelope(optimal) total volume
// (tested); the proxy is itself a valid envelope (same enclosure guarantee as fit_envelope).
#pragma once
#include <Eigen/Core>
#include <vector>

#include "envelope/fit/fit_envelope.hpp"

namespace fg {

struct ProxyFitOptions {
  int rotations = 4;  // angles about the normal; a divisor of 24 (1, 2, 3, 4, 6, 8, 12, 24)
  bool pca = true;    // also try the PCA axes of the cluster's hull vertices
};

// points, normals: N x 3 (metres, unit normals); labels: N values >= 0. opt as for fit_envelope
// (fit.method is ignored: this is the optimal-mode stand-in; fit.thickness 0 = measured, as
// fit_envelope). Returns a FitEnvelopeResult (stages all equal to the final volume). Throws
// std::invalid_argument as fit_envelope does (degenerate clusters included: the lowest label
// first, whatever the thread count), and for rotations not dividing 24.
FitEnvelopeResult fit_envelope_proxy(const std::vector<Eigen::Vector3d>& points,
                                     const std::vector<Eigen::Vector3d>& normals, const std::vector<int>& labels,
                                     const FitEnvelopeOptions& opt = {}, const ProxyFitOptions& proxy = {});

}  // namespace fg

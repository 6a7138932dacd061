// The envelope of a labelled cloud: one super-ellipsoid per cluster (fit_superellipsoid.hpp),
// clusters fitted in parallel (TBB; each writes only its own slot, so the result does not depend
// on scheduling). With cover_radius r > 0 each point is replaced by its cover hexagon
// (cover_hexagon.hpp) in the set to enclose, so the envelope holds the whole mesh, not only the
// samples. Cluster normal: the mean normal of eq. 6 renormalised, or, when opposite faces cancel
// it (|mean| < 0.5), the principal eigenvector of sum n n^T, signed along the mean.
// Thickness: opt.fit.thickness if > 0, else measured (thickness.hpp); if it cannot be measured
// (open single-face cloud), paper mode is an error and the other modes start from t = 1e-3 x the
// cloud's bounding-box diagonal (t only moves their starting centre).
// Guarantee: every input point and every hexagon corner has level <= 1 - level_margin in its
// cluster's super-ellipsoid (checked after fitting, semi-axes scaled up if needed), else status
// cannot_enclose.
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "envelope/fit_superellipsoid.hpp"

namespace fg {

struct FitEnvelopeOptions {
  FitOptions fit;             // method and per-cluster options; fit.thickness 0 = measure
  double cover_radius = 0.0;  // r (m) from `fghocbf cover_radius r`; 0 = enclose the points only
  bool parallel = true;       // fit clusters concurrently (deterministic either way)
};

struct FitEnvelopeResult {
  enum class Status { ok, cannot_enclose };
  Status status = Status::cannot_enclose;
  std::vector<SuperEllipsoid> superellipsoids;  // one per non-empty label, in label order
  std::vector<int> labels;                      // the label each one encloses
  std::vector<long> points;                     // cloud points per super-ellipsoid
  double total_volume = 0.0;                    // m^3, closed forms summed
  double thickness = 0.0;                       // t used (m)
  bool thickness_measured = false;
  FitStages stages;                             // summed over clusters
  double max_level = 0.0;                       // worst level over every checked point
  int evaluations = 0;
  std::string message;                          // why, when cannot_enclose
};

// points, normals: N x 3 (metres, unit normals); labels: N values in 0..K-1. Throws
// std::invalid_argument for empty input, mismatched sizes, a label < 0, a cluster with fewer than
// 3 points or collinear points ("cluster 3: 2 points: ..."), thickness < 0, cover_radius < 0.
FitEnvelopeResult fit_envelope(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                               const std::vector<int>& labels, const FitEnvelopeOptions& opt = {});

}  // namespace fg

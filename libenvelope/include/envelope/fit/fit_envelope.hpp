// The envelope of a labelled cloud: one super-ellipsoid per cluster (fit_superellipsoid.hpp),
// clusters fitted in parallel (TBB; each writes only its own slot, so the result does not depend
// on scheduling). With cover_radius r > 0 each point is replaced by its cover hexagon
// (cover_hexagon.hpp) in the set to enclose, so the envelope holds the whole mesh, not only the
// samples. Cluster normal: the mean normal of eq. 6 renormalised, or, when opposite faces cancel
// it (|mean| < 0.5), the principal eigenvector of sum n n^T, signed along the mean.
// Thickness: opt.fit.thickness if > 0, else measured (thickness.hpp); if it cannot be measured
// (open single-face cloud), paper mode is an error and the other modes start from t = 1e-3 x the
// cloud's bounding-box diagonal (t only moves their starting centre).
// With faces (the cloud's mesh triangles, indices into the points) each triangle is owned by one
// cluster (face_owners below) and that cluster also encloses the triangle's three vertices; a
// super-ellipsoid (n >= 1/2, convex) holding a triangle's vertices holds the whole triangle, so
// the envelope holds every face exactly, with no margin (safe by default).
// Guarantee: every point of its enclosure set (enclosure_sets below: the cluster's own points,
// plus hexagon corners or owned face vertices) has level <= 1 - level_margin in its cluster's
// super-ellipsoid (checked after fitting, semi-axes scaled up if needed; with faces up to
// 1 - 2 level_margin, so that fg-verify's certification with margin level_margin agrees despite
// rounding), else status cannot_enclose.
#pragma once
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "envelope/fit/fit_cache.hpp"
#include "envelope/fit/fit_superellipsoid.hpp"

namespace fg {

struct FitEnvelopeOptions {
  FitOptions fit;             // method and per-cluster options; fit.thickness 0 = measure
  double cover_radius = 0.0;  // r (m) from `fghocbf cover_radius r`; 0 = enclose the points only
  // Mesh triangles over the points (PointCloud::faces), or nullptr. When set, cover_radius must be
  // 0 (the faces already make the enclosure exact; both together is an error). Not owned.
  const std::vector<std::array<int, 3>>* faces = nullptr;
  bool parallel = true;       // fit clusters concurrently (deterministic either way)
  // Optimal only: rounds of Lloyd on volume after the fit (0 = off). Each round moves every
  // element (a point, its cover hexagon, or a mesh triangle) to the super-ellipsoid that holds
  // it deepest (smallest level) among those that already hold it, then refits the changed
  // clusters from their current shapes; the total volume never grows and every element stays
  // inside its owner. The envelope's clusters are then these refined sets, not the input labels
  // (`points`, `faces` count the refined membership; every point is still enclosed).
  int refine = 0;
  // With refine: at most this many merge-split moves after the Lloyd rounds (refine_partition:
  // split the largest cluster in two, merge a nearby pair into one super-ellipsoid, K kept; taken
  // only when the total volume falls, each followed by Lloyd rounds again). 0 = none.
  int merge_split = 0;
  // With refine: at most this many boundary shifts after the Lloyd rounds, before the
  // merge-split moves (refine_partition: the elements of one cluster within a band of another's
  // level move to it, which grows; the pair of largest gain, taken only when the total falls,
  // each followed by Lloyd rounds). 0 = none.
  int shift = 0;
  // With refine: a Lloyd round, shift or merge-split move that gains less than this fraction of
  // the total volume ends the rounds / is not taken (1e-3: 0.1%); in [0, 1), else
  // std::invalid_argument.
  double refine_min_gain = 1e-3;
  // Shapes already fitted to clusters (fit_cache.hpp; not owned, nullptr = none): a cluster whose
  // digest matches one is given that shape instead of being fitted again, if it encloses the
  // cluster's set (else it is fitted as usual). The result is the cold fit's.
  const std::vector<KnownFit>* known = nullptr;
};

struct FitEnvelopeResult {
  enum class Status { ok, cannot_enclose };
  Status status = Status::cannot_enclose;
  std::vector<SuperEllipsoid> superellipsoids;  // one per non-empty label, in label order
  std::vector<int> labels;                      // the label each one encloses
  std::vector<long> points;                     // cloud points per super-ellipsoid
  std::vector<long> faces;                      // faces owned per super-ellipsoid (0 without faces)
  double total_volume = 0.0;                    // m^3, closed forms summed
  double thickness = 0.0;                       // t used (m)
  bool thickness_measured = false;
  FitStages stages;                             // summed over clusters
  double max_level = 0.0;                       // worst level over every checked point
  int evaluations = 0;
  double unrefined_volume = 0.0;                // with refine: total volume before it
  int refine_rounds = 0;                        // with refine: rounds that moved something
  long refine_moves = 0;                        // with refine: element moves summed over rounds
  int merge_splits = 0;                         // with refine: merge-split moves taken
  int shifts = 0;                               // with refine: boundary shifts taken
  long shift_screens = 0;                       // with shift: candidates screened (warm refits)
  long shift_screens_reused = 0;                // with shift: candidates not screened again (their two
                                                // clusters unchanged, or the same set as the narrower band)
  std::string message;                          // why, when cannot_enclose
  // Per super-ellipsoid, the cluster's digest and the fit before the final enclosure pass
  // (fit_cache.hpp), what a later fit_envelope of the same clusters may take as `known`; empty
  // when refinement changed the clusters.
  std::vector<KnownFit> fitted;
  int reused = 0;                               // clusters taken from `known`
};

// The owner label of each face (faces: F triangles of indices into labels): the label at least
// two of its three vertices carry; when all three differ, the label whose cluster centroid (mean
// of its own points) is nearest to the triangle's centroid, ties to the smaller label. This
// keeps the owner's enclosure growth small (a straddling triangle joins the cluster it lies
// closest to) and is deterministic. Throws std::invalid_argument for an index out of range or a
// label < 0 on a face vertex.
std::vector<int> face_owners(const std::vector<Eigen::Vector3d>& points, const std::vector<int>& labels,
                             const std::vector<std::array<int, 3>>& faces);

// The exact point sets fit_envelope encloses, indexed by label (size = max label + 1; a label
// with no points gets an empty set): the label's points in input order; with cover_radius > 0
// instead the 6 cover-hexagon corners of each of them (cover_hexagon.hpp); with faces, the
// label's points followed by the vertices of the faces it owns that carry another label (in face
// order, each vertex once). A fast proxy objective (e.g. a bounding volume of these sets) sees
// what the fit must hold. Throws std::invalid_argument as fit_envelope does for sizes, labels,
// cover_radius and faces.
std::vector<std::vector<Eigen::Vector3d>> enclosure_sets(const std::vector<Eigen::Vector3d>& points,
                                                         const std::vector<Eigen::Vector3d>& normals,
                                                         const std::vector<int>& labels,
                                                         const FitEnvelopeOptions& opt = {});

// points, normals: N x 3 (metres, unit normals); labels: N values in 0..K-1. Throws
// std::invalid_argument for empty input, mismatched sizes, a label < 0, a cluster with fewer than
// 3 points or collinear points ("cluster 3: 2 points: ..."), thickness < 0, cover_radius < 0,
// cover_radius > 0 together with faces, a face index out of range.
FitEnvelopeResult fit_envelope(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                               const std::vector<int>& labels, const FitEnvelopeOptions& opt = {});

}  // namespace fg

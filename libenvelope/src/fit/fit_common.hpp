// Private to the fit part (not installed, not a public header): the pieces fit_envelope,
// fit_superellipsoid and fit_envelope_proxy share, defined once so that the proxy's poses are
// exactly poses the optimal fit evaluates (fit_proxy_test's upper bound relies on it).
#pragma once
#include <Eigen/Core>
#include <map>
#include <vector>

#include "envelope/fit/fit_superellipsoid.hpp"
#include "envelope/fit/min_volume_axes.hpp"
#include "geometry/whole_power.hpp"

namespace fg::detail {

// The fit's cluster normal: the mean normal of eq. 6 renormalised, or, when opposite faces cancel
// it (|mean| < 0.5), the principal eigenvector of sum n n^T signed along the mean
// (fit_envelope.cpp). Mode-free on purpose: fg-fit takes labels from anywhere (fg-cluster in
// either NormalMode, another tool, a hand-made cloud), so it cannot use the k-means' own rule
// (kmeans.cpp kmeans_update_normal), whose oriented form keeps a cancelled mean.
Eigen::Vector3d mode_free_cluster_normal(const std::vector<Eigen::Vector3d>& N);

// True if the points span at least a plane (fit_envelope.cpp).
bool spans_plane(const std::vector<Eigen::Vector3d>& P);

// The clusters of a labelled cloud in label order: own points (samples), the set to enclose
// (from enclosure_sets, moved out of `sets`) and the cluster normal. Throws std::invalid_argument
// for a cluster with fewer than 3 points or collinear points (fit_envelope.cpp).
struct Clusters {
  std::vector<int> keys;
  std::vector<std::vector<Eigen::Vector3d>> samples, enclose;
  std::vector<Eigen::Vector3d> normals;
};
Clusters gather_clusters(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                         const std::vector<int>& labels, std::vector<std::vector<Eigen::Vector3d>>& sets);

// fit_envelope's thickness rule: fit.thickness if > 0; else measured (thickness.hpp); else an
// error for paper mode and 1e-3 x the cloud's bounding-box diagonal for the others
// (fit_envelope.cpp). `measured` tells which.
double resolve_thickness(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                         const FitOptions& fit, bool& measured);

// The inner semi-axis solve's options of a fit: its bound, the 1e-10 duality gap, its margin
// and the exact finish when asked for.
inline MinAxesOptions axes_options(const FitOptions& opt) {
  MinAxesOptions mo{opt.min_semi_axis, 1e-10, opt.level_margin};
  mo.exact = opt.exact_axes;
  return mo;
}

// Paper pose (eqs. 9-12), fit_superellipsoid.cpp.
struct PaperPose {
  Eigen::Vector3d center;
  Eigen::Matrix3d rotation;
};
PaperPose paper_pose(const std::vector<Eigen::Vector3d>& samples, const Eigen::Vector3d& normal, double t);

// Columns normalised, made right-handed and re-orthonormalised (fit_superellipsoid.cpp).
Eigen::Matrix3d right_handed(Eigen::Matrix3d R);

// PCA axes of P (largest spread first, smallest = Z~), right-handed; mean set (fit_superellipsoid.cpp).
Eigen::Matrix3d pca_axes(const std::vector<Eigen::Vector3d>& P, Eigen::Vector3d& mean);

// The elements a partition assigns (refine_partition.cpp): element e is the pool points
// index[start[e] .. start[e+1]) - one cloud point, its 6 cover-hexagon corners, or a mesh
// triangle's 3 vertices. A cluster must enclose every point of every element it owns.
struct ElementSets {
  std::vector<Eigen::Vector3d> pool;
  std::vector<int> index, start;  // start has one entry more than there are elements
};

struct RefineStats {
  int iterations = 0;            // assign + refit rounds that moved something
  long moved = 0;                // element moves summed over rounds
  int merge_splits = 0;          // merge-split moves taken
  int shifts = 0;                // boundary shifts taken
  long shift_screens = 0;        // shift candidates screened (warm refits of both clusters)
  long shift_screens_reused = 0; // shift candidates whose screen was reused (unchanged pair, same set)
  std::vector<double> volumes;   // total volume before the first round and after each
};

// Lloyd on volume: owner (one cluster slot 0..K-1 per element) and shapes (one per slot,
// each enclosing its elements with level <= 1 - fit.level_margin) are refined in place by
// rounds of assign (each element to the shape that holds it deepest, among those holding it) and
// warm refit of the changed clusters, at most `iterations` rounds, until nothing moves or a
// round gains less than min_gain (a fraction of the total volume). The total volume never grows; each shape keeps enclosing its
// elements. Deterministic (per-element and per-cluster slots). Then up to merge_split_moves
// merge-split moves (split the largest cluster, merge the pair of other clusters that gains most
// into one slot, K kept; cold optimal fits of the new sets), each followed by Lloyd rounds again;
// a move is taken only when it lowers the total by more than min_gain of it and every element is
// inside its new owner.
// Before those, up to shift_moves boundary shifts (elements of one cluster near another move to
// it, the other grows; the pair and band of largest gain), each followed by Lloyd rounds.
RefineStats refine_partition(const ElementSets& el, std::vector<int>& owner, std::vector<SuperEllipsoid>& shapes,
                             const std::vector<Eigen::Vector3d>& cluster_normals, const FitOptions& fit,
                             int iterations, bool parallel, int merge_split_moves = 0, int shift_moves = 0,
                             double min_gain = 1e-3);

// Cheap two-sided bounds of se.level(p) = sum_j |q_j/s_j|^(2n), so that a level is computed
// (three std::pow) only where a comparison needs it. With p = 2n and k = floor(p), for u >= 0:
// u^(k+1) <= u^p <= u^k when u <= 1, u^k <= u^p <= u^(k+1) when u > 1 (a whole p: u^p = u^k),
// the whole powers by multiplication. The rounding of the bounds, of |q_j|/s_j (by the inverse) and of std::pow stays
// below 100 eps relative for p <= 32, well inside the factors 1 -+ 1e-9 applied: lo <= level <=
// hi for the level as computed. Outside 2 <= p <= 32 `usable` is false and no bound is given.
// A NaN coordinate gives NaN bounds, which decide no comparison.
class LevelBounds {
 public:
  explicit LevelBounds(const SuperEllipsoid& se)
      : se_(&se), Rt_(se.rotation.transpose()), inv_(se.semi_axes.cwiseInverse()),
        k_(static_cast<unsigned>(std::max(0.0, std::min(64.0, 2.0 * se.exponent)))),
        whole_(2.0 * se.exponent == static_cast<double>(k_)),
        usable_(2.0 * se.exponent >= 2.0 && 2.0 * se.exponent <= 32.0) {}
  bool usable() const { return usable_; }
  const SuperEllipsoid& shape() const { return *se_; }
  void bounds(const Eigen::Vector3d& p, double& lo, double& hi) const {
    const Eigen::Vector3d u = (Rt_ * (p - se_->center)).cwiseProduct(inv_).cwiseAbs();
    lo = hi = 0.0;
    for (int j = 0; j < 3; ++j) {
      const double a = whole_power(u[j], k_), b = whole_ ? a : a * u[j];  // u^k, u^(k+1)
      lo += u[j] <= 1.0 ? b : a;
      hi += u[j] <= 1.0 ? a : b;
    }
    lo *= 1.0 - 1e-9, hi *= 1.0 + 1e-9;
  }
  // Whether se.level(p) <= tau, the same answer as computing it.
  bool at_most(const Eigen::Vector3d& p, double tau) const {
    if (usable_ && tau > 1e-200) {  // far above the bounds' absolute rounding at underflow
      double lo, hi;
      bounds(p, lo, hi);
      if (lo > tau) return false;
      if (hi <= tau) return true;
    }
    return !(se_->level(p) > tau);  // a NaN level counts as within, as in a running maximum
  }

 private:
  const SuperEllipsoid* se_;
  Eigen::Matrix3d Rt_;
  Eigen::Vector3d inv_;
  unsigned k_;
  bool whole_;
  bool usable_;
};

}  // namespace fg::detail

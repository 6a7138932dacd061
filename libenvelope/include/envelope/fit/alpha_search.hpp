// The search over alpha of Remark 1: the alpha in [0, 1] whose normal-weighted k-means
// (kmeans.hpp) gives the smallest total volume of the super-ellipsoids fitted to its clusters.
// Objective (AlphaObjective): fast (default) = fit_envelope_proxy (fit_proxy.hpp: the same
// enclosure sets, exact semi-axes at 5 fixed poses, no polish; an upper bound of the optimal
// fit); full = fit_envelope with the mode fg-fit uses. fg-fit always runs the full fit after.
//   ga:    real-coded genetic algorithm: `population` individuals, `generations` generations,
//          tournament selection (size 2), blend crossover (BLX-0.5), uniform mutation (+-0.15,
//          probability 0.3), the best individual kept; seeded mt19937_64 (own uniform conversion).
//   brent: a uniform grid over [0, 1] (half the budget, at least 5 points), then Brent's
//          parabolic/golden minimisation in the bracket around the best grid point.
// Both spend at most `evaluations` distinct alphas (ga: population x generations; repeated
// alphas are cached, not re-evaluated). An alpha whose clustering cannot be fitted (a degenerate
// cluster) scores +infinity. Evaluations of one generation / of the grid run concurrently (TBB),
// results stored by index: the outcome does not depend on scheduling.
// Re-ranking (rerank R > 0, fast objective only; default 2): after the search, the R alphas of
// smallest proxy volume, alpha 0, and alpha 0 at `restarts` further k-means seeds (seed + 1 ..
// seed + restarts; default 1) are fitted in full and the smallest full volume wins (ties to the
// earlier candidate: alphas ascending at the given seed, then the restarts); `volume` is then
// that full volume, `seed` the winner's k-means seed. A clustering equal to an earlier
// candidate's is fitted once. The result is never worse than alpha 0 (Euclidean k-means, the
// baselines' clustering) under the full fit; it costs at most R + 1 + restarts full fits.
// Why the proxy, brent and the re-ranking (measurements, `fit_bench --study`): docs/envelope.md
// "The alpha search".
#pragma once
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "envelope/fit/fit_envelope.hpp"
#include "envelope/fit/fit_proxy.hpp"
#include "envelope/fit/kmeans.hpp"

namespace fg {

enum class AlphaSearchMethod { ga, brent };
// The objective per alpha: full = fit_envelope with fit.method; fast = fit_envelope_proxy
// (fit_proxy.hpp, an upper bound of the optimal fit's volume at a few fixed poses), used only
// when fit.method is optimal (the other methods are evaluated in full either way).
enum class AlphaObjective { fast, full };

struct AlphaSearchOptions {
  KMeansOptions kmeans;                         // k, normals, seed, iterations (alpha is searched)
  FitEnvelopeOptions fit;                       // method, cover radius, faces, thickness
  AlphaObjective objective = AlphaObjective::fast;
  ProxyFitOptions proxy;                        // objective fast
  AlphaSearchMethod method = AlphaSearchMethod::brent;  // docs/envelope.md "The alpha search"
  int evaluations = 12;                         // budget (brent); ga uses population x generations
  int rerank = 2;                               // fast objective: best proxy alphas refitted in full (+ alpha 0); 0 = off
  int restarts = 1;                             // with rerank: alpha 0 also at seeds seed+1 .. seed+restarts
  // With restarts: also the alpha of smallest proxy volume at those seeds (when it is not 0).
  // The proxy is nearly flat where the full volume is not (naca2410: proxy volumes within 3% of
  // each other, full volumes 2x apart), so one seed's k-means at that alpha could decide the
  // result; this lets the fitted volume choose among the seeds there too (docs/envelope.md).
  // false: alpha 0 only at the further seeds.
  bool restart_best = true;
  // With rerank: > 0 = the thickness t (m) of the re-ranking's full fits, e.g. a sector's whole
  // cloud's t when the search runs on one part, so that they are the fits fg-fit makes of the
  // whole cloud's clusters (fit_cache.hpp); 0 = the search's own t.
  double rerank_thickness = 0.0;
  int population = 6;                           // ga
  int generations = 2;                          // ga
  std::uint64_t seed = 1;                       // ga
  bool parallel = true;
  std::function<void(double)> progress;         // fraction done in [0, 1], or empty
};

struct AlphaSearchResult {
  enum class Status { ok, no_feasible_alpha };
  Status status = Status::no_feasible_alpha;
  double alpha = 0.0;
  double volume = 0.0;                            // m^3, objective (proxy or full volume) at alpha
  bool volume_is_full = false;                    // volume from the full fit (re-ranking ran)
  std::vector<std::pair<double, double>> reranked;  // (alpha, full volume) of the re-ranked candidates
  std::vector<std::uint64_t> reranked_seeds;       // the k-means seed of each of them
  std::uint64_t seed = 1;                          // the k-means seed of `clustering`
  int refits = 0;                                  // re-ranked clusterings fitted (equal ones once)
  int evaluations = 0;                            // distinct alphas evaluated
  KMeansResult clustering;                        // at alpha
  FitEnvelopeResult fit;                          // re-ranking ran: the full fit of `clustering`
                                                  // (its `fitted` digests and shapes: fit_cache.hpp)
  std::vector<std::pair<double, double>> history; // (alpha, volume) in evaluation order
};

// points, normals: N x 3 (metres, unit normals). Throws std::invalid_argument as normal_kmeans
// does, and for a budget < 1.
AlphaSearchResult search_alpha(const std::vector<Eigen::Vector3d>& points,
                               const std::vector<Eigen::Vector3d>& normals, const AlphaSearchOptions& opt = {});

}  // namespace fg

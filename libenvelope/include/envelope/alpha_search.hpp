// The search over alpha of Remark 1: the alpha in [0, 1] whose normal-weighted k-means
// (kmeans.hpp) gives the smallest total volume of the super-ellipsoids fitted to its clusters
// (fit_envelope.hpp: the same fitting code, mode and cover margin fg-fit uses).
//   ga:    real-coded genetic algorithm: `population` individuals, `generations` generations,
//          tournament selection (size 2), blend crossover (BLX-0.5), uniform mutation (+-0.15,
//          probability 0.3), the best individual kept; seeded mt19937_64 (own uniform conversion).
//   brent: a uniform grid over [0, 1] (half the budget, at least 5 points), then Brent's
//          parabolic/golden minimisation in the bracket around the best grid point.
// Both spend at most `evaluations` distinct alphas (ga: population x generations; repeated
// alphas are cached, not re-evaluated). An alpha whose clustering cannot be fitted (a degenerate
// cluster) scores +infinity. Evaluations of one generation / of the grid run concurrently (TBB),
// results stored by index: the outcome does not depend on scheduling.
#pragma once
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "envelope/fit_envelope.hpp"
#include "envelope/kmeans.hpp"

namespace fg {

enum class AlphaSearchMethod { ga, brent };

struct AlphaSearchOptions {
  KMeansOptions kmeans;                         // k, normals, seed, iterations (alpha is searched)
  FitEnvelopeOptions fit;                       // method, cover radius, thickness
  AlphaSearchMethod method = AlphaSearchMethod::ga;  // measured better (rotor37, same budget; report)
  int evaluations = 12;                         // budget (brent); ga uses population x generations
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
  double volume = 0.0;                            // m^3, total volume at alpha
  int evaluations = 0;                            // distinct alphas evaluated
  KMeansResult clustering;                        // at alpha
  std::vector<std::pair<double, double>> history; // (alpha, volume) in evaluation order
};

// points, normals: N x 3 (metres, unit normals). Throws std::invalid_argument as normal_kmeans
// does, and for a budget < 1.
AlphaSearchResult search_alpha(const std::vector<Eigen::Vector3d>& points,
                               const std::vector<Eigen::Vector3d>& normals, const AlphaSearchOptions& opt = {});

}  // namespace fg

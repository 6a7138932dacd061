// fg-cluster's flags and the run they describe: checks against the cloud, then k-means, the alpha
// search, or both part by part (main.cpp reads the cloud, calls cluster(), writes the result).
#pragma once
#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

#include "envelope/fit/alpha_search.hpp"
#include "formats/ply.hpp"

namespace fg::cluster_tool {

struct Flags {
  std::string input = "-", output = "-", alpha_s = "search", normals_s = "oriented", search_s = "brent",
              method_s = "optimal", objective_s = "fast", parts_s = "auto";
  bool ascii = false, k_per_part = false;
  AlphaSearchOptions so;
};

void add_flags(CLI::App& app, Flags& f);

struct Clustering {
  KMeansResult km;          // labels and iterations
  double alpha = 0.0;       // NaN: parts chose different alphas (see part_alphas)
  double volume = 0.0;      // objective volume of the searched alpha, m^3
  int evaluations = 0;
  int parts = 1;            // separate parts clustered one by one
  std::string part_alphas;  // "a1,a2,..." when parts > 1
  std::vector<KnownFit> fitted;  // the search's full fit of these clusters (fit_cache.hpp), or empty
};

// Checks the flags against the cloud (InputError naming `name` or the flag), completes f.so (seed,
// choices, the cloud's cover radius or faces) and clusters. cloud must outlive f.so (faces).
Clustering cluster(const PointCloud& cloud, Flags& f, std::uint64_t seed, const std::string& name);

}  // namespace fg::cluster_tool

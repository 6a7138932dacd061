// fg-cluster's flags, turned into cluster_cloud's options, and the library's statuses worded for
// them (main.cpp reads the cloud, calls cluster(), writes the result).
#pragma once
#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

#include "envelope/fit/cluster_cloud.hpp"
#include "formats/ply.hpp"

namespace fg::cluster_tool {

struct Flags {
  std::string input = "-", output = "-", alpha_s = "search", normals_s = "oriented", search_s = "brent",
              method_s = "optimal", objective_s = "fast", parts_s = "auto", weights_s = "none",
              restarts_at_s = "zero-and-best";
  bool ascii = false, k_per_part = false;
  AlphaSearchOptions so;
};

void add_flags(CLI::App& app, Flags& f);

// The flags as cluster_cloud's options (cluster_cloud.hpp): the seed, the choices and the alpha
// parsed (InputError naming the flag), the cloud's cover radius read from its comments.
ClusterCloudOptions options(const PointCloud& cloud, const Flags& f, std::uint64_t seed, const std::string& name);

// cluster_cloud on the cloud; a status other than ok becomes an InputError naming `name` and the
// flag. -v prints the search's path.
ClusterCloudResult cluster(const PointCloud& cloud, ClusterCloudOptions o, const std::string& name);

}  // namespace fg::cluster_tool

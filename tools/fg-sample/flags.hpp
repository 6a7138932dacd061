// fg-sample's flags, and the checks that turn them into the library's SurfaceSampleOptions.
#pragma once
#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "envelope/sample/sample_surface.hpp"
#include "placement.hpp"

namespace fg::sample_tool {

// Mesh mode without --max-edge: split to this fraction of the bounding-box diagonal
// (docs/envelope.md).
inline constexpr double kDefaultMaxEdgeFraction = 0.02;

struct Flags {
  std::string input = "-", output = "-";
  cli::PlacementFlags place;  // --scale, --transform (common/placement.hpp)
  double spacing = 0.0, cover_spacing = 0.0, max_edge = 0.0;
  long long points = 0;
  bool smooth = false, ascii = false, use_float = false, mesh_vertices = false, cover = false;
  int knn = 16;
  CLI::Option* o_points = nullptr;
  CLI::Option* o_spacing = nullptr;
  CLI::Option* o_max_edge = nullptr;
  CLI::Option* o_cover_spacing = nullptr;
};

void add_flags(CLI::App& app, Flags& f);
// The sampling the flags ask for (InputError naming the bad flag).
SurfaceSampleOptions sample_options(const Flags& f, std::uint64_t seed);

}  // namespace fg::sample_tool

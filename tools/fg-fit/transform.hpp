// fg-fit --place: an existing envelope moved exactly into another frame (no fit): every
// super-ellipsoid's centre placed, rotation composed, semi-axes and volume scaled
// (envelope/core/placement.hpp place_envelope); the "source" key's placement composed with it.
#pragma once
#include <string>

#include "placement.hpp"

namespace fg::fit_tool {

// Adds --place ENVELOPE and the shared --scale/--transform (common/placement.hpp).
void add_place_flags(CLI::App& app, std::string& place_path, cli::PlacementFlags& place);

// Reads place_path, writes the placed envelope to output. InputError for a non-rigid transform
// and for --scale/--transform given without --place (checked by the caller through this when
// place_path is empty: nothing is written then).
void place_envelope_file(const std::string& place_path, const cli::PlacementFlags& place,
                         const std::string& output);
void check_no_placement(const cli::PlacementFlags& place);

}  // namespace fg::fit_tool

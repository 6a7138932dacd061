#include "transform.hpp"

#include "envelope/core/placement.hpp"
#include "formats/envelope_json.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"

namespace fg::fit_tool {

void add_place_flags(CLI::App& app, std::string& place_path, cli::PlacementFlags& place) {
  app.add_option("--place", place_path,
                 "Place this envelope JSON (- for stdin) by --scale then --transform, exactly, instead of "
                 "fitting a cloud");
  cli::add_placement_flags(app, place, "envelope (--place)");
}

void check_no_placement(const cli::PlacementFlags& place) {
  if (place.scale != 1.0 || !place.transform.empty())
    throw InputError(
        "--scale/--transform: only with --place ENVELOPE (a fit keeps the cloud's frame; place the mesh "
        "with fg-sample --scale/--transform)");
}

void place_envelope_file(const std::string& place_path, const cli::PlacementFlags& place,
                         const std::string& output) {
  const Placement p = cli::placement_of(place);
  const std::string name = display_name(place_path);
  const EnvelopeFile placed = place_envelope(read_envelope(place_path), p, name);
  OutputSet outputs({place_path});
  outputs.add(output, [&](std::ostream& o) { write_envelope(o, placed); });
  outputs.commit();
}

}  // namespace fg::fit_tool

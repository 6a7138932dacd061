#include "placement.hpp"

#include <filesystem>

#include "cli.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"
#include "sha256.hpp"

namespace fg::cli {

void add_placement_flags(CLI::App& app, PlacementFlags& f, const std::string& what) {
  app.add_option("--scale", f.scale,
                 "Multiply the " + what + "'s coordinates (e.g. 0.001 for millimetres), before --transform")
      ->check(positive(1e6));
  app.add_option(
         "--transform", f.transform,
         "Rigid transform applied after --scale: 12 (3 x 4) or 16 (4 x 4) numbers, row-major, by spaces or "
         "commas")
      ->expected(1, 16)
      ->delimiter(',')
      ->check(in_range(-1e6, 1e6));  // each number, when parsed: also where the tool places nothing (fg-plot envelope without --mesh)
}

Placement placement_of(const PlacementFlags& f) {
  Placement p;
  p.scale = f.scale;
  if (!f.transform.empty()) p.transform = transform_from_numbers(f.transform, "--transform");
  validate_placement(p, "--scale/--transform");
  return p;
}

MeshSource mesh_source(const std::string& path, const std::string& bytes, const Placement& p) {
  MeshSource s;
  // The file's name without its folders: outputs do not depend on where a checkout lives (the
  // digest says which file it was).
  const std::string shown = display_name(path);
  s.mesh = path.empty() || path == "-" ? shown : std::filesystem::path(path).filename().string();
  if (!(path.empty() || path == "-")) s.sha256 = sha256_hex(bytes);
  s.placement = p;
  return s;
}

}  // namespace fg::cli

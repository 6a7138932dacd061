// --scale and --transform, one syntax and meaning on every tool that reads a mesh (fg-sample,
// fg-verify, fg-plot, fg-scene) or places an envelope (fg-fit --place):
//   --scale S          multiply the file's coordinates by S > 0 (e.g. 0.001 for millimetres)
//   --transform T...   then move them by the rigid transform T: 12 numbers (3 x 4, row-major,
//                      last row 0 0 0 1 implied) or 16 (4 x 4, row-major), separated by spaces
//                      or commas (--transform 1,0,0,0.5,0,1,0,0,0,0,1,0.3)
// world = T * (S * file). A non-rigid T (scaled, sheared, reflected, last row not 0 0 0 1) is an
// error (exit 2) naming --transform.
#pragma once
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "formats/mesh_source.hpp"

namespace fg::cli {

struct PlacementFlags {
  double scale = 1.0;
  std::vector<double> transform;  // empty: none
};

// Adds --scale and --transform to app (or a subcommand). what: what they place ("mesh", "envelope").
void add_placement_flags(CLI::App& app, PlacementFlags& f, const std::string& what = "mesh");

// The validated placement (InputError "--transform: ..." / "--scale: ...").
Placement placement_of(const PlacementFlags& f);

// The source record of a mesh file read from path ("-": stdin, no digest) with placement p:
// the file's name without its folders, the SHA-256 of bytes (the file's content).
MeshSource mesh_source(const std::string& path, const std::string& bytes, const Placement& p);

}  // namespace fg::cli

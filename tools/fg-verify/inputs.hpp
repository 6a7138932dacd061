// fg-verify's inputs: the mesh placed as --scale/--transform ask, its own precision, and the
// checks that mesh and envelope are in one frame.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "envelope/core/placement.hpp"
#include "formats/envelope_json.hpp"
#include "formats/mesh_source.hpp"
#include "geometry/superellipsoid.hpp"
#include "geometry/triangle_mesh.hpp"

namespace fg::verify_tool {

struct Inputs {
  std::string mesh_path, env_name;
  TriangleMesh mesh;              // placed, world frame
  CoordinatePrecision precision;  // of the mesh file (placement.hpp)
  MeshSource source;              // the mesh file and the placement applied here
  EnvelopeFile file;
  std::vector<SuperEllipsoid> envelope;
};

// Reads both (InputError naming the file), then: an envelope whose recorded source is this very
// mesh file (same SHA-256) but placed differently is an error naming both placements; one made
// from another file gets a warning naming both files; overlapping boxes whose centres are more
// than half the mesh's diagonal apart get a warning naming both boxes and placements (boxes
// apart are verify_envelope's error).
Inputs read_inputs(const std::string& mesh_path, const std::string& env_path, const Placement& placement);

}  // namespace fg::verify_tool

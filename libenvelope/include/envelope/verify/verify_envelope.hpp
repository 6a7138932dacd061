// Full verification of an envelope against the blade mesh: coverage (verify_coverage),
// union volume (union_volume), the blade's own volume and tightness for closed meshes, and
// free space / clearance for cascades (measure_free_space). World frame, metres.
// The report is a JSON object (verify_report_json) with every figure; deterministic for the
// same inputs and seed (no timings in it).
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "envelope/verify/free_space.hpp"
#include "envelope/core/mesh.hpp"
#include "geometry/superellipsoid.hpp"
#include "envelope/verify/union_volume.hpp"
#include "envelope/verify/verify_coverage.hpp"

namespace fg {

struct VerifyOptions {
  CoverageOptions coverage;    // defaults documented there
  UnionVolumeOptions volume;
  FreeSpaceOptions free_space;
  bool compute_volume = true;  // false: skip the union volume
};

struct VerifyResult {
  std::size_t vertices = 0, triangles = 0;
  MeshTopology topology;
  double mesh_area = 0.0;                 // m^2
  std::optional<double> blade_volume;     // m^3, closed meshes only ("open mesh" otherwise)
  std::size_t superellipsoids = 0;
  double total_volume = 0.0;              // sum of closed forms, overlaps counted twice
  std::optional<UnionVolumeResult> union_volume;
  double overlap = 0.0;                   // total_volume - union volume
  std::optional<double> tightness;        // blade volume / union volume (closed meshes)
  CoverageResult coverage;
  FreeSpaceResult free_space;
};

// Throws std::invalid_argument when the envelope is empty, a super-ellipsoid is invalid, the
// mesh has no triangles, or no super-ellipsoid's box overlaps the mesh's box ("envelope does not
// overlap the mesh: they are in different frames (placement or units) (mesh box [..], envelope
// box [..])"), or the two boxes' diagonals differ by more than a factor 20 ("envelope and mesh
// sizes differ by a factor F: different units or frames? ...").
VerifyResult verify_envelope(const TriangleMesh& mesh, const std::vector<SuperEllipsoid>& envelope,
                             const VerifyOptions& opt = {});

// The report object (figures only; callers add inputs and timing).
nlohmann::json verify_report_json(const VerifyResult& r);

}  // namespace fg

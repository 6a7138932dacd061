// Where a cloud or an envelope came from: the mesh file, its digest, and the placement that put
// it in the world frame (formats/README.md "Units and frames"). Written by fg-sample into the cloud as
// one PLY comment line, carried by fg-cluster (comments are kept), turned by fg-fit into the
// envelope's "source" key, and compared by fg-verify with the placement it applies itself.
#pragma once
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace fg {

// A mesh's placement in the world frame: world = transform * (scale * file), i.e. the file's
// coordinates multiplied by scale (> 0, finite), then moved by the rigid transform (rotation
// part orthonormal to 1e-6 with determinant +1, last row 0 0 0 1).
struct Placement {
  double scale = 1.0;
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();
  bool is_identity() const { return scale == 1.0 && transform == Eigen::Matrix4d::Identity(); }
};

// Throws InputError "<what>: not rigid (...)", "<what>: non-finite entry", "<what>: scale must
// be a positive finite number, got x" (what: e.g. "--transform", "e.json: source").
void validate_placement(const Placement& p, const std::string& what);

// The transform from 12 (3 x 4, last row implied) or 16 (4 x 4) numbers, row-major; validated
// as above (InputError naming `what`, e.g. "--transform: expected 12 or 16 numbers, got 9").
Eigen::Matrix4d transform_from_numbers(const std::vector<double>& v, const std::string& what);

// True when a and b place a mesh the same way: scales within 1e-9 relative, rotation entries
// within 1e-9, translations within 1e-9 m (x (1 + |t|)).
bool same_placement(const Placement& a, const Placement& b);

// "scale 0.001, transform [[r00, r01, r02, tx], [...], [...]]" or "scale 1, no transform".
std::string placement_text(const Placement& p);

struct MeshSource {
  std::string mesh;                   // the file's name without its folders (or <stdin>)
  std::optional<std::string> sha256;  // 64 lower-case hex digits of the file's bytes (absent for stdin)
  Placement placement;
};

// The PLY comment (without "comment "):
//   fghocbf source scale S transform t00 t01 t02 t03 t10 .. t23 [sha256 HEX] mesh NAME
// NAME is the rest of the line (bytes outside printable ASCII written as '?').
std::string source_comment(const MeshSource& s);
// The first `fghocbf source ` line of comments, or none. Throws InputError naming `name` for a
// malformed one ("cloud.ply: comment 'fghocbf source ...': ...").
std::optional<MeshSource> read_source_comment(const std::vector<std::string>& comments,
                                              const std::string& name);

// The envelope JSON value of the top-level "source" key:
//   {"mesh": NAME, "sha256": HEX (when known), "scale": S, "transform": [[4 numbers] x 4 rows]}
nlohmann::json source_json(const MeshSource& s);
// The "source" key of an envelope's extra keys (EnvelopeFile::extra), or none. Throws
// InputError "<name>: source.<key>: ..." for a malformed one.
std::optional<MeshSource> read_source_json(const nlohmann::json& extra, const std::string& name);

}  // namespace fg

// Envelope JSON (formats/README.md "Envelope: JSON"): format "fghocbf.envelope", version 1.
#pragma once
#include <Eigen/Core>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "geometry/superellipsoid.hpp"

namespace fg {

// One super-ellipsoid as stored in the file. The math lives in geometry/ (SuperEllipsoid);
// this is only the record.
struct EnvelopeRecord {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // COLUMNS are the local axes
  Eigen::Vector3d semi_axes = Eigen::Vector3d::Ones();     // a, b, c > 0, metres
  double exponent = 1.0;                                   // paper's n >= 1 (powers are 2n)
  long points = 0;                                         // points enclosed (from the fit)
  double volume = 0.0;                                     // closed form
  nlohmann::json extra = nlohmann::json::object();         // other keys, kept on round trip
};

inline constexpr std::size_t kMaxEnvelopeBytes = std::size_t{4} << 20;  // 4 MiB (1000 entries: ~0.4 MB)
inline constexpr std::size_t kMaxSuperellipsoids = 1000;

struct EnvelopeFile {
  std::string units = "m";
  std::string method = "fg-normal-kmeans";
  double alpha = 0.0;
  bool has_alpha = true;
  std::vector<EnvelopeRecord> superellipsoids;
  double total_volume = 0.0;
  nlohmann::json extra = nlohmann::json::object();  // other top-level keys (provenance, ...)
};

// Validates every field: format name (else "not an fghocbf envelope (format 'x')"), version
// (integer; higher than 1 -> "version N is newer than this reader (1)"), units == "m",
// superellipsoids non-empty array, center/semi_axes 3 finite numbers, semi_axes > 0,
// rotation 3x3 finite and orthonormal with det +1 (tolerance 1e-6), exponent finite >= 1,
// points integer >= 0, volume finite >= 0. Errors name the element:
// "env.json: superellipsoids[2].semi_axes[1]: must be > 0, got -0.1". Throws InputError.
// Work bounds: at most kMaxEnvelopeBytes of JSON and kMaxSuperellipsoids entries
// ("superellipsoids: 20000 entries, more than the limit of 1000"), so that every tool reading an
// envelope (pairwise checks in verification and plotting) finishes in a bounded time.
EnvelopeFile read_envelope(std::istream& in, const std::string& name);
EnvelopeFile read_envelope(const std::string& path);

// Writes with format/version first, doubles in shortest round-trip form, 2-space indent.
// Does not recompute volumes (libenvelope does).
void write_envelope(std::ostream& out, const EnvelopeFile& env);
void write_envelope(const std::string& path, const EnvelopeFile& env,
                    const std::vector<std::string>& inputs = {});

// Between a file's records and the geometry (no validation: readers validated the record).
SuperEllipsoid superellipsoid_from_record(const EnvelopeRecord& r);
std::vector<SuperEllipsoid> superellipsoids_of(const EnvelopeFile& env);
// points: how many cloud points it was fitted to; volume from the closed form.
EnvelopeRecord to_record(const SuperEllipsoid& s, long points);

}  // namespace fg

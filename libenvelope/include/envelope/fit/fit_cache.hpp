// A fit handed down the pipe (one full fit fewer). fg-cluster's alpha search fits the
// clustering it chooses in full (the re-ranking of alpha_search.hpp), and fg-fit would then fit
// the very same clusters again. The search's winner is written with the labelled cloud as one
// comment per cluster: its shape and a digest of everything the fit of that cluster depends on
// (the cluster's own points, its normal, its enclosure set, every FitOptions value, and a
// version of the fit code). fit_envelope takes a shape whose digest matches instead of fitting
// that cluster again (still checking that it encloses the set), so fg-fit writes the same bytes
// as a cold fit and runs one full fit fewer. Any other cloud, label, option, method or fit
// version gives another digest, and the cluster is fitted as usual.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "envelope/fit/fit_superellipsoid.hpp"

namespace fg {

struct KnownFit {
  std::uint64_t digest = 0;
  SuperEllipsoid shape;  // the fit's result before fit_envelope's final enclosure pass
};

// FNV-1a (64 bit) over the bytes of: a version tag of the fit code, samples (M x 3, metres),
// normal, enclose (the set fit_superellipsoid encloses, in order) and the FitOptions values
// (warm_start must be unset: a warm-started fit is not cached).
std::uint64_t cluster_digest(const std::vector<Eigen::Vector3d>& samples, const Eigen::Vector3d& normal,
                             const std::vector<Eigen::Vector3d>& enclose, const FitOptions& opt);

// "fghocbf fit <digest, 16 hex digits> cx cy cz r00 r01 r02 r10 r11 r12 r20 r21 r22 a b c n
// <checksum, 16 hex digits>", every number in shortest round-trip form (the shape reads back to
// the same doubles); the checksum covers the digest and the 16 numbers.
std::string known_fit_comment(const KnownFit& f);

// The known fits in PLY comment lines (the lines above; any other line is skipped, and so is a
// malformed "fghocbf fit" line or one whose checksum does not match its numbers: a cache entry
// that cannot be read or trusted is only a fit not saved).
std::vector<KnownFit> read_known_fits(const std::vector<std::string>& comments);

}  // namespace fg

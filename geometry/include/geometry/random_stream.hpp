// Reproducible random numbers: the same (seed, stream) gives the same sequence on every
// platform and standard library (std::mt19937_64 is fully specified; the distributions of
// <random> are not, so the double conversion is done here).
#pragma once
#include <cstdint>
#include <random>

namespace fg {

// Uniform double in [0, 1) from one 64-bit draw (its top 53 bits): identical on every library.
inline double uniform01(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

class RandomStream {
 public:
  // Independent streams for parallel chunks: the engine is seeded from a SplitMix64 mix of
  // (seed, stream), so chunk c of a job gives the same numbers whichever thread runs it.
  explicit RandomStream(std::uint64_t seed, std::uint64_t stream = 0)
      : engine_(mix(mix(seed) ^ (stream * 0xD1B54A32D192ED03ull + 0x8CB92BA72F3D8DD7ull))) {}

  // Uniform in [0, 1): the top 53 bits of one engine output.
  double uniform() { return uniform01(engine_()); }
  std::uint64_t next() { return engine_(); }

  // SplitMix64's output mix (also for deriving seeds elsewhere, e.g. verify's per-triangle streams).
  static std::uint64_t mix(std::uint64_t z) {
    z += 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace fg

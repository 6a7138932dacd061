// Typed metadata a point cloud carries between tools (formats/README.md "Point cloud: PLY"): one record
// instead of free-text `comment fghocbf ...` lines. The lines stay the file format: write_metadata
// renders exactly the lines the tools have always written, read_metadata reads them (and the older
// cluster lines without normals/search/objective keys). Other comments are neither read nor changed.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace fg {

// The `fghocbf cluster ...` line of fg-cluster: key value pairs, in this order when written:
//   cluster k K [alpha A] seed S normals M [parts P alphas a1,a2,...]
//           [evaluations E volume V search brent|ga objective fast [rerank R] | objective full]
struct ClusterMetadata {
  int k = 0;                     // number of clusters
  std::optional<double> alpha{};   // weight of the normal term; absent when parts chose different ones
  std::uint64_t seed = 1;
  std::string normals{};           // oriented | unoriented
  std::optional<int> parts{};      // separate parts clustered one by one (fg-cluster --parts auto), > 1
  std::string part_alphas{};       // with parts: "a1,a2,...", one alpha per part, as written
  std::string weights{};           // "area" with fg-cluster --weights area, else empty (none)
  struct Search {                // present when alpha was searched
    int evaluations = 0;
    double volume = 0.0;         // m^3, the search's objective volume
    std::string method{};          // brent | ga
    std::string objective{};       // fast | full
    std::optional<int> rerank{};   // objective fast with re-ranking (> 0)
  };
  std::optional<Search> search{};
};

// Every `fghocbf` line the sampler and fg-cluster write, each field optional. Written in this order:
//   input triangles N | sampler MODE [seed S] [max_edge L] | points N | spacing H | knn K |
//   sampler cover spacing H | cover_radius R | faces F | normals smooth | cluster ...
struct CloudMetadata {
  std::optional<std::uint64_t> input_triangles{};  // triangles of the input mesh (0 for a cloud)
  std::string sampler{};                 // uniform | blue-noise | cover | given-normals | estimated-normals
                                       // | mesh-vertices; empty: no sampler line
  std::optional<std::uint64_t> sampler_seed{};
  std::optional<double> max_edge{};      // mesh-vertices: longest edge after splitting, m
  std::optional<std::uint64_t> points{}; // uniform: points asked for
  std::optional<double> spacing{};       // blue-noise: minimum distance, m
  std::optional<int> knn{};              // estimated-normals: neighbours per point
  std::optional<double> cover_spacing{}; // cover: grid spacing h, m
  std::optional<double> cover_radius{};  // cover: every surface point lies within this of a sample, m
  std::optional<std::uint64_t> faces{};  // mesh-vertices: triangles carried as PLY faces
  bool smooth_normals = false;         // `normals smooth`
  std::optional<ClusterMetadata> cluster{};
};

// Largest cover radius a cloud may carry, metres (a blade's is under a millimetre).
inline constexpr double kMaxCoverRadius = 1e3;

// The comment lines (without the `comment ` keyword) for every field that is set, in the order above.
std::vector<std::string> write_metadata(const CloudMetadata& m);
// Appends write_metadata(m) to comments.
void append_metadata(std::vector<std::string>& comments, const CloudMetadata& m);

// Reads the `fghocbf` lines of comments; other lines are skipped. The first line giving a key wins
// (for the cluster line: the first cluster line holding the key, so a re-clustered cloud keeps its
// first values, as fg-fit always read them). Throws InputError naming `name` for the values tools
// rely on: "cloud.ply: comment 'fghocbf cover_radius x': cover_radius must be a number in [0, 1000] m"
// (at most kMaxCoverRadius),
// "cloud.ply: comment cluster alpha: not a number 'x'". Other malformed values are left unset.
CloudMetadata read_metadata(const std::vector<std::string>& comments, const std::string& name);

}  // namespace fg

// fg-plot sweep: total envelope volume against K for each envelope method (the paper's Fig. 6
// comparison), from the envelope table the pipelines write.
//   One panel per mesh (named by the mesh), log10 volume axis; method j (methods sorted by name)
//   is drawn in method_color(name, j, opt.method_colors) as a line through its points ordered by K, with a filled
//   disc (radius 5, exact colour, no anti-aliasing) on every point; later methods draw over earlier.
#pragma once
#include <iosfwd>
#include <string>
#include <vector>

#include "plot/plot_image.hpp"

namespace fg {

struct SweepRow {
  std::string mesh, method;
  double k = 0;             // number of super-ellipsoids (integer >= 1)
  double total_volume = 0;  // m^3, > 0
};

// CSV: '#' comment lines and blank lines allowed before the header; the header names at least
// mesh,method,k,total_volume (any order; other columns ignored); fields split at commas, no
// quoting. Errors (InputError) name the line: "table.csv: line 7: k: not a number 'x'",
// "table.csv: line 7: total_volume must be > 0 (log axis), got 0", "table.csv: header: missing
// column 'k'", "table.csv: no rows".
// Work bounds: at most kMaxSweepBytes of text, kMaxSweepRows rows, k <= kMaxSweepK;
// plot_sweep draws at most kMaxSweepPanels meshes (a 1,000-mesh table asked for 2.2 GB of
// picture) and as many methods.
inline constexpr std::size_t kMaxSweepBytes = std::size_t{16} << 20;
inline constexpr std::size_t kMaxSweepRows = 100'000;
inline constexpr double kMaxSweepK = 1e6;
inline constexpr std::size_t kMaxSweepPanels = 16;
std::vector<SweepRow> read_sweep_table(std::istream& in, const std::string& name);
std::vector<SweepRow> read_sweep_table(const std::string& path);  // "-" is stdin

struct PlotSweepOptions {
  int width = 1400, height = 0;  // height 0: 520 pixels per row of panels + title
  std::string mesh;              // non-empty: only this mesh (InputError if absent from the rows)
  std::string title = "Total envelope volume against K (Fig. 6)";
  MethodColors method_colors;    // the caller's method -> colour table (plot_image.hpp)
};

// Panels in mesh name order, two per row (one if a single mesh). Each panel: u = K, v = volume
// (log_v, m^3). Throws std::invalid_argument for no rows, non-positive volume or K < 1.
Figure plot_sweep(const std::vector<SweepRow>& rows, const PlotSweepOptions& opt = {});

}  // namespace fg

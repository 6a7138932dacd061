#include "plot/plot_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <istream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "draw.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"

namespace fg {
namespace {
std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string f;
  std::istringstream ss(line);
  while (std::getline(ss, f, ',')) out.push_back(trim(f));
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}
}  // namespace

std::vector<SweepRow> read_sweep_table(std::istream& in, const std::string& name) {
  std::string line;
  int lineno = 0;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    header = split(t);
    break;
  }
  if (header.empty()) throw InputError(name + ": no header row");
  int col[4];
  const char* need[4] = {"mesh", "method", "k", "total_volume"};
  for (int i = 0; i < 4; ++i) {
    const auto it = std::find(header.begin(), header.end(), need[i]);
    if (it == header.end()) throw InputError(name + ": header: missing column '" + need[i] + "'");
    col[i] = static_cast<int>(it - header.begin());
  }
  std::vector<SweepRow> rows;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string t = trim(line);
    if (t.empty()) continue;
    const std::string where = name + ": line " + std::to_string(lineno);
    const std::vector<std::string> f = split(t);
    if (f.size() != header.size())
      throw InputError(where + ": expected " + std::to_string(header.size()) + " fields, got " +
                       std::to_string(f.size()));
    SweepRow r;
    r.mesh = f[col[0]];
    r.method = f[col[1]];
    if (r.mesh.empty()) throw InputError(where + ": mesh: empty");
    if (r.method.empty()) throw InputError(where + ": method: empty");
    r.k = parse_finite(f[col[2]], where + ": k");
    if (r.k < 1 || r.k != std::floor(r.k))
      throw InputError(where + ": k must be an integer >= 1, got " + f[col[2]]);
    r.total_volume = parse_finite(f[col[3]], where + ": total_volume");
    if (!(r.total_volume > 0))
      throw InputError(where + ": total_volume must be > 0 (log axis), got " + f[col[3]]);
    if (r.k > kMaxSweepK) throw InputError(where + ": k must be at most " + format_double(kMaxSweepK) + ", got " + f[col[2]]);
    if (rows.size() >= kMaxSweepRows)
      throw InputError(where + ": more than the limit of " + std::to_string(kMaxSweepRows) + " rows");
    rows.push_back(r);
  }
  if (in.bad()) throw InputError(name + ": read error");
  if (rows.empty()) throw InputError(name + ": no rows");
  return rows;
}

std::vector<SweepRow> read_sweep_table(const std::string& path) {
  std::istringstream in(read_all(path, kMaxSweepBytes));
  return read_sweep_table(in, display_name(path));
}

Figure plot_sweep(const std::vector<SweepRow>& all, const PlotSweepOptions& opt) {
  if (opt.width < 500) throw std::invalid_argument("plot_sweep: width must be at least 500 pixels");
  std::vector<SweepRow> rows;
  for (const SweepRow& r : all)
    if (opt.mesh.empty() || r.mesh == opt.mesh) rows.push_back(r);
  if (rows.empty()) {
    if (!opt.mesh.empty()) throw InputError("plot_sweep: no rows for mesh '" + opt.mesh + "'");
    throw std::invalid_argument("plot_sweep: no rows");
  }
  for (const SweepRow& r : rows)
    if (!(r.total_volume > 0) || !(r.k >= 1))
      throw std::invalid_argument("plot_sweep: row " + r.mesh + "/" + r.method +
                                  " needs k >= 1 and volume > 0");

  std::set<std::string> meshes, methods_set;
  for (const SweepRow& r : rows) {
    meshes.insert(r.mesh);
    methods_set.insert(r.method);
  }
  const std::vector<std::string> methods(methods_set.begin(), methods_set.end());
  if (meshes.size() > kMaxSweepPanels)
    throw InputError("sweep table: " + std::to_string(meshes.size()) + " meshes, more than the limit of " +
                     std::to_string(kMaxSweepPanels) + " panels in one figure (plot one mesh at a time)");
  if (methods.size() > kMaxSweepPanels)
    throw InputError("sweep table: " + std::to_string(methods.size()) + " methods, more than the limit of " +
                     std::to_string(kMaxSweepPanels) + " in one figure");
  const int n = static_cast<int>(meshes.size());
  const int cols = n == 1 ? 1 : 2, nrows = (n + cols - 1) / cols;
  const int top = 75, legend_w = 240;
  const int height = opt.height > 0 ? opt.height : top + 520 * nrows;
  if (height < top + 200 * nrows) throw std::invalid_argument("plot_sweep: height too small for the panels");
  cv::Mat img = plot::new_canvas(opt.width, height);
  const int cell_w = (opt.width - legend_w) / cols, cell_h = (height - top) / nrows;

  Figure fig;
  int pi = 0;
  for (const std::string& mesh : meshes) {
    double k0 = 1e300, k1 = -1e300, v0 = 1e300, v1 = -1e300;
    for (const SweepRow& r : rows)
      if (r.mesh == mesh) {
        k0 = std::min(k0, r.k);
        k1 = std::max(k1, r.k);
        v0 = std::min(v0, std::log10(r.total_volume));
        v1 = std::max(v1, std::log10(r.total_volume));
      }
    const double kpad = std::max(0.5, 0.05 * (k1 - k0));
    const double vpad = std::max(0.08, 0.08 * (v1 - v0));
    const cv::Rect cell((pi % cols) * cell_w, top + (pi / cols) * cell_h, cell_w, cell_h);
    const cv::Rect area(cell.x + 90, cell.y + 32, cell.width - 110, cell.height - 95);
    PanelMap p = plot::make_panel(mesh, area, plot::view_xy(), k0 - kpad, k1 + kpad, v0 - vpad, v1 + vpad,
                                  false, true);
    plot::AxisStyle st;
    st.title = mesh;
    st.x_label = "K (number of super-ellipsoids)";
    st.y_label = "total volume [m^3]";
    st.integer_x = true;
    plot::draw_axes(img, p, st);
    for (std::size_t j = 0; j < methods.size(); ++j) {
      std::vector<SweepRow> m;
      for (const SweepRow& r : rows)
        if (r.mesh == mesh && r.method == methods[j]) m.push_back(r);
      std::stable_sort(m.begin(), m.end(), [](const SweepRow& a, const SweepRow& b) { return a.k < b.k; });
      std::vector<Eigen::Vector3d> pts;
      // PanelMap::to_pixel(p) has no log: give it log10 values through a linear copy.
      PanelMap lin = p;
      lin.log_v = false;
      for (const SweepRow& r : m) pts.emplace_back(r.k, std::log10(r.total_volume), 0.0);
      const Color c = method_color(methods[j], static_cast<int>(j), opt.method_colors);
      plot::draw_polyline(img, lin, pts, c, 2, false);
      for (const SweepRow& r : m) plot::draw_marker(img, p, p.to_pixel(r.k, r.total_volume), c, 5);
    }
    plot::draw_frame(img, p);
    fig.panels.push_back(p);
    ++pi;
  }
  std::vector<plot::LegendEntry> entries;
  for (std::size_t j = 0; j < methods.size(); ++j)
    entries.push_back({methods[j], method_color(methods[j], static_cast<int>(j), opt.method_colors), plot::LegendEntry::line});
  plot::draw_legend(img, opt.width - legend_w + 15, top + 20, "Envelope method", entries);
  char sub[128];
  std::snprintf(sub, sizeof sub, "%zu rows, %d mesh%s, %zu method%s; lower is a larger operational space",
                rows.size(), n, n == 1 ? "" : "es", methods.size(), methods.size() == 1 ? "" : "s");
  plot::draw_figure_title(img, opt.title, sub);
  fig.image = plot::to_image(img);
  return fig;
}

}  // namespace fg

#include "plot/plot_envelope.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "draw.hpp"

namespace fg {
namespace {

struct View {
  const char* name;
  const char* title;
  Eigen::Matrix<double, 2, 3> view;
  Eigen::Vector3d toward;
  const char* xl;
  const char* yl;
};

void check_inputs(const PointCloud& cloud, const std::vector<SuperEllipsoid>& envelope,
                  const PlotEnvelopeOptions& opt) {
  if (opt.width < 600 || opt.height < 450)
    throw std::invalid_argument("plot_envelope: picture must be at least 600 x 450 pixels, got " +
                                std::to_string(opt.width) + " x " + std::to_string(opt.height));
  if (cloud.has_labels() && cloud.labels.size() != cloud.points.size())
    throw std::invalid_argument("plot_envelope: " + std::to_string(cloud.labels.size()) + " labels for " +
                                std::to_string(cloud.points.size()) + " points");
  if (cloud.points.empty() && envelope.empty())
    throw std::invalid_argument("plot_envelope: nothing to draw (no points, no super-ellipsoids)");
}

// Everything that must be in view, within the plotting range.
std::vector<Eigen::Vector3d> plot_extent(const PointCloud& cloud, const std::vector<SuperEllipsoid>& envelope,
                                         const TriangleMesh* mesh) {
  check_plot_range(cloud.points, "cloud point");
  std::vector<Eigen::Vector3d> extent = cloud.points;
  for (std::size_t i = 0; i < envelope.size(); ++i) {
    Eigen::Vector3d lo, hi;
    envelope[i].aabb(lo, hi);
    check_plot_range({lo, hi}, "super-ellipsoid " + std::to_string(i) + " bounding box corner");
    for (int k = 0; k < 8; ++k)
      extent.emplace_back(k & 1 ? hi[0] : lo[0], k & 2 ? hi[1] : lo[1], k & 4 ? hi[2] : lo[2]);
  }
  if (mesh) check_plot_range(mesh->vertices, "mesh vertex");
  if (mesh) extent.insert(extent.end(), mesh->vertices.begin(), mesh->vertices.end());
  return extent;
}

// Every stride-th point, far to near so the nearer ones stay visible.
void draw_points(cv::Mat& img, const PanelMap& p, const PointCloud& cloud, const Eigen::Vector3d& toward,
                 std::size_t stride) {
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < cloud.points.size(); i += stride) idx.push_back(i);
  std::vector<double> depth(cloud.points.size());
  for (std::size_t i : idx) depth[i] = toward.dot(cloud.points[i]);
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return depth[a] < depth[b]; });
  cv::Mat roi = plot::panel_roi(img, p);
  for (std::size_t i : idx) {
    const Color c = cluster_color(cloud.has_labels() ? cloud.labels[i] : -1);
    cv::circle(roi, plot::to_roi(p, p.to_pixel(cloud.points[i])), 1, plot::cv_color(c), cv::FILLED, cv::LINE_8);
  }
}

// Legend: clusters present (label -> count), then the outlines and the mesh.
void draw_envelope_legend(cv::Mat& img, const PointCloud& cloud, const std::vector<SuperEllipsoid>& envelope,
                          const TriangleMesh* mesh, int x, int y) {
  std::map<int, std::size_t> counts;
  if (cloud.has_labels())
    for (int l : cloud.labels) ++counts[l];
  else if (!cloud.points.empty())
    counts[-1] = cloud.points.size();
  std::vector<plot::LegendEntry> entries;
  const std::size_t kMaxRows = 14;
  for (const auto& [label, n] : counts) {
    if (entries.size() == kMaxRows) {
      entries.push_back(
          {"... " + std::to_string(counts.size() - kMaxRows) + " more", kBackground, plot::LegendEntry::box});
      break;
    }
    const std::string name = label < 0 ? "unassigned" : "cluster " + std::to_string(label);
    entries.push_back({name + " (" + std::to_string(n) + ")", cluster_color(label), plot::LegendEntry::box});
  }
  const int below = plot::draw_legend(img, x, y, "Points (count)", entries);
  entries.clear();
  for (std::size_t k = 0; k < envelope.size() && k < kMaxRows; ++k)
    entries.push_back({"super-ellipsoid " + std::to_string(k), outline_color(static_cast<int>(k)),
                       plot::LegendEntry::outline});
  if (envelope.size() > kMaxRows)
    entries.push_back(
        {"... " + std::to_string(envelope.size() - kMaxRows) + " more", kBackground, plot::LegendEntry::box});
  if (mesh) entries.push_back({"blade mesh", Color{194, 200, 208}, plot::LegendEntry::box});
  plot::draw_legend(img, x, below + 14, "Envelope", entries);
}

}  // namespace

Figure plot_envelope(const PointCloud& cloud, const std::vector<SuperEllipsoid>& envelope,
                     const TriangleMesh* mesh, const PlotEnvelopeOptions& opt) {
  check_inputs(cloud, envelope, opt);
  const std::vector<Eigen::Vector3d> extent = plot_extent(cloud, envelope, mesh);
  const std::size_t stride =
      std::max<std::size_t>(1, (cloud.points.size() + opt.max_points - 1) / opt.max_points);

  cv::Mat img = plot::new_canvas(opt.width, opt.height);
  const int legend_w = 240, top = 75;
  const int cell_w = (opt.width - legend_w) / 2, cell_h = (opt.height - top) / 2;

  Eigen::Vector3d toward_oblique;
  const Eigen::Matrix<double, 2, 3> obl =
      plot::view_oblique(opt.azimuth_deg, opt.elevation_deg, &toward_oblique);
  char obl_title[96];
  std::snprintf(obl_title, sizeof obl_title, "Oblique view (azimuth %g, elevation %g deg)", opt.azimuth_deg,
                opt.elevation_deg);
  const View views[4] = {{"XY", "Top view (XY)", plot::view_xy(), {0, 0, 1}, "x [mm]", "y [mm]"},
                         {"XZ", "Front view (XZ)", plot::view_xz(), {0, -1, 0}, "x [mm]", "z [mm]"},
                         {"YZ", "Side view (YZ)", plot::view_yz(), {1, 0, 0}, "y [mm]", "z [mm]"},
                         {"oblique", obl_title, obl, toward_oblique, "", ""}};

  Figure fig;
  for (int vi = 0; vi < 4; ++vi) {
    const View& v = views[vi];
    const cv::Rect cell((vi % 2) * cell_w, top + (vi / 2) * cell_h, cell_w, cell_h);
    const cv::Rect area(cell.x + 90, cell.y + 32, cell.width - 110, cell.height - 95);
    double ulo, uhi, vlo, vhi;
    plot::view_range(extent, v.view, 0.05, 1e-3, &ulo, &uhi, &vlo, &vhi);
    PanelMap p = plot::make_panel(v.name, area, v.view, ulo, uhi, vlo, vhi, true);
    plot::AxisStyle st;
    st.title = v.title;
    st.x_label = v.xl;
    st.y_label = v.yl;
    st.u_scale = st.v_scale = 1000.0;
    st.ticks = vi < 3;  // tick values on an oblique view would mislead; it gets the scale bar only
    plot::draw_axes(img, p, st);
    if (mesh) plot::draw_mesh(img, p, *mesh, v.toward);
    draw_points(img, p, cloud, v.toward, stride);
    for (std::size_t k = 0; k < envelope.size(); ++k)
      plot::draw_outline(img, p, envelope[k], outline_color(static_cast<int>(k)), 2);
    plot::draw_scale_bar(img, p);
    plot::draw_triad(img, p);
    plot::draw_frame(img, p);
    fig.panels.push_back(p);
  }

  draw_envelope_legend(img, cloud, envelope, mesh, opt.width - legend_w + 15, top + 20);
  double total = 0.0;
  for (const SuperEllipsoid& se : envelope) total += se.volume();
  char sub[160];
  std::snprintf(sub, sizeof sub, "%zu points, %zu super-ellipsoids, total volume %.4g m^3 (%.4g cm^3)",
                cloud.points.size(), envelope.size(), total, total * 1e6);
  plot::draw_figure_title(img, opt.title, sub);
  fig.image = plot::to_image(img);
  return fig;
}

}  // namespace fg

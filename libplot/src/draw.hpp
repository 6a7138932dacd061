// Internal drawing helpers shared by the plot_* figures (not installed, not public).
#pragma once
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "geometry/triangle_mesh.hpp"
#include "plot/plot_image.hpp"
#include "geometry/superellipsoid.hpp"

namespace fg::plot {

cv::Scalar cv_color(Color c);
cv::Mat new_canvas(int width, int height);
Image to_image(const cv::Mat& m);
cv::Point round_pt(const Eigen::Vector2d& p);

// Text with FONT_HERSHEY_SIMPLEX; align 0 left, 1 centred, 2 right of x; y is the baseline.
void put_text(cv::Mat& img, const std::string& s, int x, int y, double scale, Color c, int align = 0,
              int thickness = 1);
// Width in pixels of put_text's rendering of s.
int text_width(const std::string& s, double scale, int thickness = 1);
// Text rotated 90 degrees counter-clockwise, centred on (x, y).
void put_text_vertical(cv::Mat& img, const std::string& s, int x, int y, double scale, Color c);

// Round tick values inside [lo, hi], about `target` of them; `step` is their spacing.
std::vector<double> nice_ticks(double lo, double hi, int target, double* step);
std::string format_tick(double v, double step);
// Largest 1, 2 or 5 x 10^k not above `approx` (approx > 0).
double nice_length(double approx);
std::string format_length(double metres);  // "20 mm", "1.5 m", "500 um"

// A panel over `area` showing [u_lo, u_hi] x [v_lo, v_hi]; with equal_aspect the ranges grow
// (centred) so one metre is the same number of pixels both ways.
PanelMap make_panel(const std::string& name, const cv::Rect& area, const Eigen::Matrix<double, 2, 3>& view,
                    double u_lo, double u_hi, double v_lo, double v_hi, bool equal_aspect,
                    bool log_v = false);
// Range of view * p over points, padded by `pad` of the extent (a zero extent becomes `min_extent`).
void view_range(const std::vector<Eigen::Vector3d>& pts, const Eigen::Matrix<double, 2, 3>& view, double pad,
                double min_extent, double* u_lo, double* u_hi, double* v_lo, double* v_hi);

// The plot-area-sized sub-image (one pixel wider and taller so the frame lines fit) and the
// offset that turns image pixels into sub-image pixels; drawing into it clips for free.
cv::Mat panel_roi(cv::Mat& img, const PanelMap& p);
cv::Point to_roi(const PanelMap& p, const Eigen::Vector2d& pixel);

struct AxisStyle {
  std::string title, x_label, y_label;
  double u_scale = 1.0, v_scale = 1.0;  // tick labels show value * scale (1000: metres shown as mm)
  bool ticks = true;
  bool u_ticks = true;     // false: no ticks on the horizontal axis (the caller labels it)
  bool v_ticks = true;     // false: no ticks on the vertical axis (the caller draws its own)
  bool integer_x = false;  // only whole-number ticks on the horizontal axis
};
// Light grid, ticks and tick labels, axis labels, panel title, frame. Call before the data;
// call draw_frame after it so data never hides the axis lines.
void draw_axes(cv::Mat& img, const PanelMap& p, const AxisStyle& style);
void draw_frame(cv::Mat& img, const PanelMap& p);
// A scale bar of a round world length at the bottom-left of an equal-aspect world panel.
void draw_scale_bar(cv::Mat& img, const PanelMap& p);
// A small x/y/z direction triad (red/green/blue) at the bottom-right of a world panel.
void draw_triad(cv::Mat& img, const PanelMap& p);

struct LegendEntry {
  std::string label;
  Color color;
  enum Kind { box, line, dashed, outline } kind = box;
};
// Entries from (x, y) downwards; returns the row below the last entry. legend_width: the widest
// entry's width in pixels (swatch, gap and label), so a caller can make room for it.
int legend_width(const std::vector<LegendEntry>& entries);
int draw_legend(cv::Mat& img, int x, int y, const std::string& heading,
                const std::vector<LegendEntry>& entries);
void draw_figure_title(cv::Mat& img, const std::string& title, const std::string& subtitle);

// The projected outline (silhouette) of se in image pixels: a super-ellipsoid with n >= 1 is
// convex, so its projection is the convex hull of projected surface points (surface_grid).
std::vector<Eigen::Vector2d> silhouette(const PanelMap& p, const SuperEllipsoid& se);
void draw_outline(cv::Mat& img, const PanelMap& p, const SuperEllipsoid& se, Color c, int thickness);
// Flat-shaded mesh, far triangles first (painter's order on depth along `toward_viewer`).
void draw_mesh(cv::Mat& img, const PanelMap& p, const TriangleMesh& mesh,
               const Eigen::Vector3d& toward_viewer);
void draw_polyline(cv::Mat& img, const PanelMap& p, const std::vector<Eigen::Vector3d>& pts, Color c,
                   int thickness, bool dashed);
// A filled disc marker, drawn without anti-aliasing so its centre pixel has exactly colour c.
void draw_marker(cv::Mat& img, const PanelMap& p, const Eigen::Vector2d& pixel, Color c, int radius);

// The view rows for the standard views.
Eigen::Matrix<double, 2, 3> view_xy();
Eigen::Matrix<double, 2, 3> view_xz();
Eigen::Matrix<double, 2, 3> view_yz();
// Orthographic view from azimuth/elevation (degrees): u horizontal, v up; `toward_viewer` out.
Eigen::Matrix<double, 2, 3> view_oblique(double azimuth_deg, double elevation_deg,
                                         Eigen::Vector3d* toward_viewer);

}  // namespace fg::plot

// The pictures' common ground: an 8-bit raster, the world->pixel mapping of one panel, the fixed
// colours, and PNG encoding. OpenCV stays inside src/plot; nothing here needs its headers.
//   Pixel convention: column c grows to the right, row r grows downwards, (0, 0) is the top-left
//   pixel; PanelMap::to_pixel returns subpixel coordinates, the pixel hit is their lround().
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace fg {

struct Color {
  std::uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Color&) const = default;
};

// Row-major, 3 bytes per pixel in B, G, R order (OpenCV's order), no padding.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> bgr;
  Color at(int col, int row) const;  // throws std::out_of_range outside the image
};

// One panel of a figure: its plot area in pixels and how world (or chart) coordinates land on it.
//   (u, v) = view * p for a world point p (metres, base frame); charts use (u, v) directly.
//   If log_v, v is shown as log10(v) and v_lo/v_hi are log10 values.
//   column = x + (u - u_lo) / (u_hi - u_lo) * width,  row = y + height - (v - v_lo) / (v_hi - v_lo) * height.
// The frame (axis lines) is drawn on column x (left), row y + height (bottom).
struct PanelMap {
  std::string name;                         // "XY", "XZ", "YZ", "oblique", "top", "detour", ...
  int x = 0, y = 0, width = 1, height = 1;  // plot area, pixels
  Eigen::Matrix<double, 2, 3> view = Eigen::Matrix<double, 2, 3>::Identity();  // rows: world dirs of u, v
  double u_lo = 0, u_hi = 1, v_lo = 0, v_hi = 1;
  bool log_v = false;

  Eigen::Vector2d to_pixel(double u, double v) const;        // (column, row), subpixel
  Eigen::Vector2d to_pixel(const Eigen::Vector3d& p) const;  // to_pixel(view * p)
  Eigen::Vector2i pixel(const Eigen::Vector3d& p) const;     // rounded to the pixel hit
  Eigen::Vector2i pixel(double u, double v) const;
};

// A figure: the picture and its panels (in drawing order), so tests can find where a point lands.
struct Figure {
  Image image;
  std::vector<PanelMap> panels;
  const PanelMap& panel(const std::string& name) const;  // throws std::out_of_range
};

// Fixed colours. Background is white; axes and text are black.
inline constexpr Color kBackground{255, 255, 255};
inline constexpr Color kAxis{0, 0, 0};
// Cluster / super-ellipsoid i: a fixed 12-colour palette, repeating (i < 0: grey).
Color cluster_color(int i);
// Super-ellipsoid i's outline: cluster_color(i) with each channel scaled by 0.55 (truncated).
Color outline_color(int i);
// Method -> colour, the caller's styles (libplot knows no method names; fg-plot passes its own).
using MethodColors = std::vector<std::pair<std::string, Color>>;
// The colour `table` gives `name` (first match); a name not in it takes a fixed 5-colour palette
// (orange, purple, brown, pink, cyan) by series index, skipping the colours the table uses, so
// no unlisted method looks like a listed one. The reference trajectory is kReference.
Color method_color(const std::string& name, int index, const MethodColors& table = {});
inline constexpr Color kReference{40, 40, 40};

// Plotting range: every world coordinate drawn lies within +-kMaxPlotCoordinate metres
// and every time within +-kMaxPlotTime seconds; beyond, the figures refuse the input (InputError)
// instead of allocating for it (1e308 coordinates cost gigabytes and hung the axis ticks).
inline constexpr double kMaxPlotCoordinate = 1e6;
inline constexpr double kMaxPlotTime = 1e6;
// Throws InputError("<what> <i>: coordinate <v> m is outside the plotting range (|c| <= 1e+06 m)").
void check_plot_range(const std::vector<Eigen::Vector3d>& points, const std::string& what);

// PNG bytes of the image (lossless, no timestamp or other varying chunk: same image, same bytes).
std::string encode_png(const Image& image);

}  // namespace fg

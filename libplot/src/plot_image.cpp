#include "plot/plot_image.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string>

#include "formats/error.hpp"
#include "formats/io.hpp"

namespace fg {

Color Image::at(int col, int row) const {
  if (col < 0 || row < 0 || col >= width || row >= height)
    throw std::out_of_range("Image::at: pixel (" + std::to_string(col) + ", " + std::to_string(row) +
                            ") outside " + std::to_string(width) + " x " + std::to_string(height));
  const std::size_t i = (static_cast<std::size_t>(row) * width + col) * 3;
  return Color{bgr[i + 2], bgr[i + 1], bgr[i]};
}

Eigen::Vector2d PanelMap::to_pixel(double u, double v) const {
  if (log_v) v = std::log10(v);
  return {x + (u - u_lo) / (u_hi - u_lo) * width, y + height - (v - v_lo) / (v_hi - v_lo) * height};
}
Eigen::Vector2d PanelMap::to_pixel(const Eigen::Vector3d& p) const {
  const Eigen::Vector2d uv = view * p;
  return to_pixel(uv[0], uv[1]);
}
Eigen::Vector2i PanelMap::pixel(const Eigen::Vector3d& p) const {
  const Eigen::Vector2d c = to_pixel(p);
  return {static_cast<int>(std::lround(c[0])), static_cast<int>(std::lround(c[1]))};
}
Eigen::Vector2i PanelMap::pixel(double u, double v) const {
  const Eigen::Vector2d c = to_pixel(u, v);
  return {static_cast<int>(std::lround(c[0])), static_cast<int>(std::lround(c[1]))};
}

const PanelMap& Figure::panel(const std::string& name) const {
  for (const PanelMap& p : panels)
    if (p.name == name) return p;
  throw std::out_of_range("Figure::panel: no panel '" + name + "'");
}

Color cluster_color(int i) {
  // Tableau-like qualitative palette, chosen to stay distinct from black axes and the white page.
  static constexpr std::array<Color, 12> kPalette{{{31, 119, 180},
                                                   {255, 127, 14},
                                                   {44, 160, 44},
                                                   {214, 39, 40},
                                                   {148, 103, 189},
                                                   {140, 86, 75},
                                                   {227, 119, 194},
                                                   {188, 189, 34},
                                                   {23, 190, 207},
                                                   {174, 199, 232},
                                                   {255, 152, 150},
                                                   {197, 176, 213}}};
  if (i < 0) return Color{150, 150, 150};
  return kPalette[static_cast<std::size_t>(i) % kPalette.size()];
}

Color outline_color(int i) {
  const Color c = cluster_color(i);
  return Color{static_cast<std::uint8_t>(c.r * 0.55), static_cast<std::uint8_t>(c.g * 0.55),
               static_cast<std::uint8_t>(c.b * 0.55)};
}

Color method_color(const std::string& name, int index, const MethodColors& table) {
  for (const auto& [method, color] : table)
    if (method == name) return color;
  static constexpr std::array<Color, 5> kOthers{
      {{255, 127, 14}, {148, 103, 189}, {140, 86, 75}, {227, 119, 194}, {23, 190, 207}}};
  std::vector<Color> free;
  for (const Color& c : kOthers)
    if (std::none_of(table.begin(), table.end(), [&](const auto& e) { return e.second == c; })) free.push_back(c);
  if (free.empty()) free.assign(kOthers.begin(), kOthers.end());
  return free[static_cast<std::size_t>(index < 0 ? 0 : index) % free.size()];
}

std::string encode_png(const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.bgr.size() != static_cast<std::size_t>(image.width) * image.height * 3)
    throw std::invalid_argument("encode_png: image buffer does not match its size");
  const cv::Mat m(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.bgr.data()));
  std::vector<uchar> buf;
  if (!cv::imencode(".png", m, buf, {cv::IMWRITE_PNG_COMPRESSION, 6}))
    throw std::runtime_error("encode_png: OpenCV could not encode the image");
  return std::string(buf.begin(), buf.end());
}

void check_plot_range(const std::vector<Eigen::Vector3d>& points, const std::string& what) {
  for (std::size_t i = 0; i < points.size(); ++i)
    for (int k = 0; k < 3; ++k)
      if (!(std::abs(points[i][k]) <= kMaxPlotCoordinate))
        throw InputError(what + " " + std::to_string(i) + ": coordinate " + format_double(points[i][k]) +
                         " m is outside the plotting range (|c| <= " + format_double(kMaxPlotCoordinate) + " m)");
}

}  // namespace fg

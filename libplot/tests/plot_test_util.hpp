// Pixel checks shared by the plot tests.
#pragma once
#include <Eigen/Core>
#include <cstdlib>
#include <fstream>
#include <set>
#include <string>
#include <tuple>

#include "plot/plot_image.hpp"

namespace fg::test {

inline std::size_t distinct_colors(const Image& img) {
  std::set<std::tuple<int, int, int>> s;
  for (std::size_t i = 0; i + 2 < img.bgr.size(); i += 3)
    s.emplace(img.bgr[i], img.bgr[i + 1], img.bgr[i + 2]);
  return s.size();
}

inline std::size_t non_background(const Image& img) {
  std::size_t n = 0;
  for (std::size_t i = 0; i + 2 < img.bgr.size(); i += 3)
    if (img.bgr[i] != 255 || img.bgr[i + 1] != 255 || img.bgr[i + 2] != 255) ++n;
  return n;
}

inline bool close_color(Color a, Color b, int tol) {
  return std::abs(a.r - b.r) <= tol && std::abs(a.g - b.g) <= tol && std::abs(a.b - b.b) <= tol;
}

// Is there a pixel within `radius` of (col, row) whose colour is within tol of c?
inline bool color_near(const Image& img, const Eigen::Vector2i& px, Color c, int radius, int tol) {
  for (int dr = -radius; dr <= radius; ++dr)
    for (int dc = -radius; dc <= radius; ++dc) {
      const int x = px[0] + dc, y = px[1] + dr;
      if (x < 0 || y < 0 || x >= img.width || y >= img.height) continue;
      if (close_color(img.at(x, y), c, tol)) return true;
    }
  return false;
}

// With FG_PLOT_DUMP=dir set, writes the picture there for a human look (never needed to pass).
inline void dump(const std::string& name, const Image& img) {
  if (const char* dir = std::getenv("FG_PLOT_DUMP")) {
    std::ofstream(std::string(dir) + "/" + name + ".png", std::ios::binary) << encode_png(img);
  }
}

}  // namespace fg::test

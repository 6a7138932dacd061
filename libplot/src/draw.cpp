#include "draw.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "geometry/tessellate.hpp"

namespace fg::plot {
namespace {
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr int kShift = 4;  // subpixel bits for anti-aliased drawing
constexpr double kSub = 16.0;
const Color kGrid{228, 228, 228};

cv::Point sub_pt(const PanelMap& p, const Eigen::Vector2d& px) {
  return {static_cast<int>(std::lround((px[0] - p.x) * kSub)),
          static_cast<int>(std::lround((px[1] - p.y) * kSub))};
}
}  // namespace

cv::Scalar cv_color(Color c) { return cv::Scalar(c.b, c.g, c.r); }

cv::Mat new_canvas(int width, int height) { return cv::Mat(height, width, CV_8UC3, cv_color(kBackground)); }

Image to_image(const cv::Mat& m) {
  Image img;
  img.width = m.cols;
  img.height = m.rows;
  img.bgr.resize(static_cast<std::size_t>(m.cols) * m.rows * 3);
  for (int r = 0; r < m.rows; ++r)
    std::copy(m.ptr<std::uint8_t>(r), m.ptr<std::uint8_t>(r) + m.cols * 3,
              img.bgr.begin() + static_cast<std::ptrdiff_t>(r) * m.cols * 3);
  return img;
}

cv::Point round_pt(const Eigen::Vector2d& p) {
  return {static_cast<int>(std::lround(p[0])), static_cast<int>(std::lround(p[1]))};
}

void put_text(cv::Mat& img, const std::string& s, int x, int y, double scale, Color c, int align,
              int thickness) {
  int baseline = 0;
  const cv::Size sz = cv::getTextSize(s, kFont, scale, thickness, &baseline);
  int x0 = x;
  if (align == 1) x0 = x - sz.width / 2;
  if (align == 2) x0 = x - sz.width;
  cv::putText(img, s, {x0, y}, kFont, scale, cv_color(c), thickness, cv::LINE_AA);
}

int text_width(const std::string& s, double scale, int thickness) {
  int baseline = 0;
  return cv::getTextSize(s, kFont, scale, thickness, &baseline).width;
}

int legend_width(const std::vector<LegendEntry>& entries) {
  int w = 0;
  for (const LegendEntry& e : entries) w = std::max(w, 30 + text_width(e.label, 0.45));
  return w;
}

void put_text_vertical(cv::Mat& img, const std::string& s, int x, int y, double scale, Color c) {
  int baseline = 0;
  const cv::Size sz = cv::getTextSize(s, kFont, scale, 1, &baseline);
  cv::Mat t(sz.height + baseline + 4, sz.width + 4, CV_8UC3, cv_color(kBackground));
  cv::putText(t, s, {2, sz.height + 2}, kFont, scale, cv_color(c), 1, cv::LINE_AA);
  cv::Mat r;
  cv::rotate(t, r, cv::ROTATE_90_COUNTERCLOCKWISE);
  const int x0 = x - r.cols / 2, y0 = y - r.rows / 2;
  const cv::Rect dst = cv::Rect(x0, y0, r.cols, r.rows) & cv::Rect(0, 0, img.cols, img.rows);
  if (dst.area() <= 0) return;
  r(cv::Rect(dst.x - x0, dst.y - y0, dst.width, dst.height)).copyTo(img(dst));
}

std::vector<double> nice_ticks(double lo, double hi, int target, double* step_out) {
  std::vector<double> out;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return out;
  const double raw = (hi - lo) / std::max(target, 1);
  if (!std::isfinite(raw) || !(raw > 0)) return out;  // hi - lo overflowed, or underflowed to 0
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double r = raw / mag;
  const double step = (r < 1.5 ? 1.0 : r < 3.0 ? 2.0 : r < 7.0 ? 5.0 : 10.0) * mag;
  if (!std::isfinite(step) || !(step > 0)) return out;
  const double k0 = std::ceil(lo / step - 1e-9);
  // About `target` ticks; the bound also ends the loop where (k0 + i) * step stops growing (a range
  // narrow against its magnitude).
  const int max_ticks = 4 * std::max(target, 1) + 4;
  for (int i = 0; i < max_ticks; ++i) {
    double v = (k0 + i) * step;
    if (!std::isfinite(v) || v > hi + 1e-9 * step) break;
    if (std::abs(v) < 1e-9 * step) v = 0.0;
    if (!out.empty() && !(v > out.back())) break;
    out.push_back(v);
  }
  if (step_out) *step_out = step;
  return out;
}

std::string format_tick(double v, double step) {
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s == "-0" || s.rfind("-0.", 0) == 0) {
    bool zero = s.find_first_not_of("-0.") == std::string::npos;
    if (zero) s = s.substr(1);
  }
  return s;
}

double nice_length(double approx) {
  const double mag = std::pow(10.0, std::floor(std::log10(approx)));
  const double r = approx / mag;
  return (r >= 5.0 ? 5.0 : r >= 2.0 ? 2.0 : 1.0) * mag;
}

std::string format_length(double m) {
  char buf[64];
  if (m >= 1.0)
    std::snprintf(buf, sizeof buf, "%g m", m);
  else if (m >= 1e-3)
    std::snprintf(buf, sizeof buf, "%g mm", m * 1e3);
  else
    std::snprintf(buf, sizeof buf, "%g um", m * 1e6);
  return buf;
}

PanelMap make_panel(const std::string& name, const cv::Rect& area, const Eigen::Matrix<double, 2, 3>& view,
                    double u_lo, double u_hi, double v_lo, double v_hi, bool equal_aspect, bool log_v) {
  PanelMap p;
  p.name = name;
  p.x = area.x;
  p.y = area.y;
  p.width = std::max(area.width, 1);
  p.height = std::max(area.height, 1);
  p.view = view;
  p.log_v = log_v;
  if (!(u_hi > u_lo)) u_hi = u_lo + 1.0;
  if (!(v_hi > v_lo)) v_hi = v_lo + 1.0;
  if (equal_aspect) {
    const double s = std::min(p.width / (u_hi - u_lo), p.height / (v_hi - v_lo));  // pixels per metre
    const double uc = 0.5 * (u_lo + u_hi), vc = 0.5 * (v_lo + v_hi);
    u_lo = uc - 0.5 * p.width / s;
    u_hi = uc + 0.5 * p.width / s;
    v_lo = vc - 0.5 * p.height / s;
    v_hi = vc + 0.5 * p.height / s;
  }
  p.u_lo = u_lo;
  p.u_hi = u_hi;
  p.v_lo = v_lo;
  p.v_hi = v_hi;
  return p;
}

void view_range(const std::vector<Eigen::Vector3d>& pts, const Eigen::Matrix<double, 2, 3>& view, double pad,
                double min_extent, double* u_lo, double* u_hi, double* v_lo, double* v_hi) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(0.0), hi = Eigen::Vector2d::Constant(0.0);
  bool first = true;
  for (const Eigen::Vector3d& q : pts) {
    const Eigen::Vector2d uv = view * q;
    if (!std::isfinite(uv[0]) || !std::isfinite(uv[1])) continue;
    if (first) {
      lo = hi = uv;
      first = false;
    }
    lo = lo.cwiseMin(uv);
    hi = hi.cwiseMax(uv);
  }
  const double ext = std::max({hi[0] - lo[0], hi[1] - lo[1], min_extent});
  for (int i = 0; i < 2; ++i) {
    const double grow = std::max(0.0, min_extent - (hi[i] - lo[i])) * 0.5 + pad * ext;
    lo[i] -= grow;
    hi[i] += grow;
  }
  *u_lo = lo[0];
  *u_hi = hi[0];
  *v_lo = lo[1];
  *v_hi = hi[1];
}

cv::Mat panel_roi(cv::Mat& img, const PanelMap& p) {
  const cv::Rect r = cv::Rect(p.x, p.y, p.width + 1, p.height + 1) & cv::Rect(0, 0, img.cols, img.rows);
  return img(r);
}

cv::Point to_roi(const PanelMap& p, const Eigen::Vector2d& px) {
  return {static_cast<int>(std::lround(px[0])) - p.x, static_cast<int>(std::lround(px[1])) - p.y};
}

void draw_frame(cv::Mat& img, const PanelMap& p) {
  cv::rectangle(img, {p.x, p.y}, {p.x + p.width, p.y + p.height}, cv_color(kAxis), 1, cv::LINE_8);
}

void draw_axes(cv::Mat& img, const PanelMap& p, const AxisStyle& st) {
  const int bottom = p.y + p.height;
  if (st.ticks) {
    double step = 1.0;
    const int nx = std::max(2, p.width / 110);
    std::vector<double> ut;
    if (st.u_ticks) ut = nice_ticks(p.u_lo * st.u_scale, p.u_hi * st.u_scale, nx, &step);
    if (st.u_ticks && st.integer_x && step < 1.0) {
      step = 1.0;
      ut.clear();
      for (double v = std::ceil(p.u_lo); v <= p.u_hi && ut.size() < 1000; v += 1.0) ut.push_back(v);
    }
    for (double v : ut) {
      const int col = static_cast<int>(std::lround(p.to_pixel(v / st.u_scale, p.log_v ? 1.0 : 0.0)[0]));
      cv::line(img, {col, p.y + 1}, {col, bottom - 1}, cv_color(kGrid), 1, cv::LINE_8);
      cv::line(img, {col, bottom}, {col, bottom + 5}, cv_color(kAxis), 1, cv::LINE_8);
      put_text(img, format_tick(v, step), col, bottom + 20, 0.42, kAxis, 1);
    }
    std::vector<std::pair<double, std::string>> vt;  // (v in panel units, label)
    if (!st.v_ticks) {
    } else if (p.log_v) {
      const bool minor = p.v_hi - p.v_lo < 2.5;
      for (int k = static_cast<int>(std::floor(p.v_lo)); k <= static_cast<int>(std::ceil(p.v_hi)); ++k)
        for (int m : {1, 2, 5}) {
          if (m != 1 && !minor) continue;
          const double lv = k + std::log10(static_cast<double>(m));
          if (lv < p.v_lo - 1e-9 || lv > p.v_hi + 1e-9) continue;
          char buf[32];
          std::snprintf(buf, sizeof buf, "%de%d", m, k);
          vt.emplace_back(lv, buf);
        }
    } else {
      const int ny = std::max(2, p.height / 70);
      for (double v : nice_ticks(p.v_lo * st.v_scale, p.v_hi * st.v_scale, ny, &step))
        vt.emplace_back(v / st.v_scale, format_tick(v, step));
    }
    for (const auto& [v, label] : vt) {
      const double row_d = p.y + p.height - (v - p.v_lo) / (p.v_hi - p.v_lo) * p.height;
      const int row = static_cast<int>(std::lround(row_d));
      cv::line(img, {p.x + 1, row}, {p.x + p.width - 1, row}, cv_color(kGrid), 1, cv::LINE_8);
      cv::line(img, {p.x - 5, row}, {p.x, row}, cv_color(kAxis), 1, cv::LINE_8);
      put_text(img, label, p.x - 8, row + 5, 0.42, kAxis, 2);
    }
  }
  if (!st.x_label.empty()) put_text(img, st.x_label, p.x + p.width / 2, bottom + 42, 0.5, kAxis, 1);
  if (!st.y_label.empty()) put_text_vertical(img, st.y_label, p.x - 62, p.y + p.height / 2, 0.5, kAxis);
  if (!st.title.empty()) put_text(img, st.title, p.x + p.width / 2, p.y - 10, 0.58, kAxis, 1, 1);
  draw_frame(img, p);
}

void draw_scale_bar(cv::Mat& img, const PanelMap& p) {
  const double metres_per_px = (p.u_hi - p.u_lo) / p.width;
  const double len = nice_length(0.22 * (p.u_hi - p.u_lo));
  const int px = static_cast<int>(std::lround(len / metres_per_px));
  const int x0 = p.x + 16, y0 = p.y + p.height - 16;
  cv::rectangle(img, {x0 - 6, y0 - 30}, {x0 + px + 6, y0 + 6}, cv_color(kBackground), cv::FILLED);
  cv::rectangle(img, {x0, y0 - 3}, {x0 + px, y0}, cv_color(kAxis), cv::FILLED, cv::LINE_8);
  cv::line(img, {x0, y0 - 8}, {x0, y0}, cv_color(kAxis), 1, cv::LINE_8);
  cv::line(img, {x0 + px, y0 - 8}, {x0 + px, y0}, cv_color(kAxis), 1, cv::LINE_8);
  put_text(img, format_length(len), x0 + px / 2, y0 - 12, 0.45, kAxis, 1);
}

void draw_triad(cv::Mat& img, const PanelMap& p) {
  const cv::Point o{p.x + p.width - 45, p.y + p.height - 45};
  const Color cols[3] = {{200, 0, 0}, {0, 150, 0}, {0, 0, 220}};
  const char* names[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector2d d = p.view.col(i);
    if (d.norm() < 0.15) continue;
    const cv::Point e{o.x + static_cast<int>(std::lround(28 * d[0])),
                      o.y - static_cast<int>(std::lround(28 * d[1]))};
    cv::arrowedLine(img, o, e, cv_color(cols[i]), 2, cv::LINE_AA, 0, 0.25);
    put_text(img, names[i], e.x + static_cast<int>(8 * d[0]) - 4, e.y - static_cast<int>(8 * d[1]) + 5, 0.45,
             cols[i]);
  }
}

int draw_legend(cv::Mat& img, int x, int y, const std::string& heading,
                const std::vector<LegendEntry>& entries) {
  if (!heading.empty()) {
    put_text(img, heading, x, y + 14, 0.55, kAxis, 0, 1);
    y += 26;
  }
  for (const LegendEntry& e : entries) {
    const cv::Scalar c = cv_color(e.color);
    const int cy = y + 7;
    switch (e.kind) {
      case LegendEntry::box:
        cv::rectangle(img, {x, y}, {x + 20, y + 13}, c, cv::FILLED, cv::LINE_8);
        break;
      case LegendEntry::line:
        cv::line(img, {x, cy}, {x + 22, cy}, c, 3, cv::LINE_8);
        break;
      case LegendEntry::dashed:
        cv::line(img, {x, cy}, {x + 8, cy}, c, 2, cv::LINE_8);
        cv::line(img, {x + 14, cy}, {x + 22, cy}, c, 2, cv::LINE_8);
        break;
      case LegendEntry::outline:
        cv::ellipse(img, {x + 11, cy}, {11, 6}, 0, 0, 360, c, 2, cv::LINE_AA);
        break;
    }
    put_text(img, e.label, x + 30, y + 12, 0.45, kAxis);
    y += 22;
  }
  return y;
}

void draw_figure_title(cv::Mat& img, const std::string& title, const std::string& subtitle) {
  put_text(img, title, img.cols / 2, 32, 0.85, kAxis, 1, 2);
  if (!subtitle.empty()) put_text(img, subtitle, img.cols / 2, 56, 0.48, Color{70, 70, 70}, 1);
}

std::vector<Eigen::Vector2d> silhouette(const PanelMap& p, const SuperEllipsoid& se) {
  std::vector<cv::Point2f> px;
  for (const Eigen::Vector3d& q : surface_grid(se, 61, 120)) {
    const Eigen::Vector2d c = p.to_pixel(q);
    px.emplace_back(static_cast<float>(c[0]), static_cast<float>(c[1]));
  }
  std::vector<cv::Point2f> hull;
  cv::convexHull(px, hull, false, true);
  std::vector<Eigen::Vector2d> out;
  for (const cv::Point2f& h : hull) out.emplace_back(h.x, h.y);
  return out;
}

void draw_outline(cv::Mat& img, const PanelMap& p, const SuperEllipsoid& se, Color c, int thickness) {
  std::vector<cv::Point> pts;
  for (const Eigen::Vector2d& h : silhouette(p, se)) pts.push_back(sub_pt(p, h));
  if (pts.size() < 2) return;
  cv::Mat roi = panel_roi(img, p);
  cv::polylines(roi, std::vector<std::vector<cv::Point>>{pts}, true, cv_color(c), thickness, cv::LINE_AA,
                kShift);
}

void draw_mesh(cv::Mat& img, const PanelMap& p, const TriangleMesh& mesh, const Eigen::Vector3d& toward) {
  std::vector<double> depth(mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Eigen::Vector3i& f = mesh.triangles[t];
    depth[t] = toward.dot(mesh.vertices[f[0]] + mesh.vertices[f[1]] + mesh.vertices[f[2]]);
  }
  std::vector<std::size_t> order(mesh.triangles.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return depth[a] < depth[b]; });
  cv::Mat roi = panel_roi(img, p);
  for (std::size_t t : order) {
    const Eigen::Vector3i& f = mesh.triangles[t];
    const Eigen::Vector3d n = mesh.normal(t);
    const double lit = std::abs(n.dot(toward));
    const int g = static_cast<int>(std::lround(170.0 + 60.0 * lit));
    cv::Point tri[3];
    for (int k = 0; k < 3; ++k) tri[k] = sub_pt(p, p.to_pixel(mesh.vertices[f[k]]));
    cv::fillConvexPoly(roi, tri, 3, cv::Scalar(g + 8 > 255 ? 255 : g + 8, g, g - 6), cv::LINE_8, kShift);
  }
}

void draw_polyline(cv::Mat& img, const PanelMap& p, const std::vector<Eigen::Vector3d>& pts, Color c,
                   int thickness, bool dashed) {
  if (pts.size() < 2) return;
  cv::Mat roi = panel_roi(img, p);
  std::vector<Eigen::Vector2d> px;
  for (const Eigen::Vector3d& q : pts) px.push_back(p.to_pixel(q));
  if (!dashed) {
    std::vector<cv::Point> s;
    for (const Eigen::Vector2d& q : px) s.push_back(sub_pt(p, q));
    cv::polylines(roi, std::vector<std::vector<cv::Point>>{s}, false, cv_color(c), thickness, cv::LINE_AA,
                  kShift);
    return;
  }
  const double dash = 10.0, gap = 6.0;
  double phase = 0.0;  // position within the dash+gap period
  for (std::size_t i = 1; i < px.size(); ++i) {
    const Eigen::Vector2d a = px[i - 1], b = px[i];
    const double len = (b - a).norm();
    double s = 0.0;
    while (s < len) {
      const bool on = phase < dash;
      const double room = on ? dash - phase : dash + gap - phase;
      const double step = std::min(room, len - s);
      if (on) {
        const Eigen::Vector2d q0 = a + (b - a) * (s / len), q1 = a + (b - a) * ((s + step) / len);
        cv::line(roi, sub_pt(p, q0), sub_pt(p, q1), cv_color(c), thickness, cv::LINE_AA, kShift);
      }
      s += step;
      phase += step;
      if (phase >= dash + gap) phase -= dash + gap;
    }
  }
}

void draw_marker(cv::Mat& img, const PanelMap& p, const Eigen::Vector2d& px, Color c, int radius) {
  cv::Mat roi = panel_roi(img, p);
  cv::circle(roi, to_roi(p, px), radius, cv_color(c), cv::FILLED, cv::LINE_8);
}

Eigen::Matrix<double, 2, 3> view_xy() {
  Eigen::Matrix<double, 2, 3> v;
  v << 1, 0, 0, 0, 1, 0;
  return v;
}
Eigen::Matrix<double, 2, 3> view_xz() {
  Eigen::Matrix<double, 2, 3> v;
  v << 1, 0, 0, 0, 0, 1;
  return v;
}
Eigen::Matrix<double, 2, 3> view_yz() {
  Eigen::Matrix<double, 2, 3> v;
  v << 0, 1, 0, 0, 0, 1;
  return v;
}
Eigen::Matrix<double, 2, 3> view_oblique(double az_deg, double el_deg, Eigen::Vector3d* toward) {
  const double az = az_deg * 3.14159265358979323846 / 180.0, el = el_deg * 3.14159265358979323846 / 180.0;
  const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  const Eigen::Vector3d right(-std::sin(az), std::cos(az), 0.0);
  const Eigen::Vector3d up = d.cross(right);
  Eigen::Matrix<double, 2, 3> v;
  v.row(0) = right.transpose();
  v.row(1) = up.transpose();
  if (toward) *toward = d;
  return v;
}

}  // namespace fg::plot

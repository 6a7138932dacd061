#include "plot/plot_trajectories.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "draw.hpp"
#include "geometry/detour.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"

namespace fg {
namespace {
const Color kObstacleFill{222, 228, 238};
const Color kObstacleLine{90, 100, 125};

std::vector<Eigen::Vector3d> ref_points(const Reference& r) {
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; i < r.t.size(); ++i) out.emplace_back(r.x[i], r.y[i], r.z[i]);
  return out;
}

Eigen::Vector3d interpolate(const Reference& r, double t) {
  const auto& T = r.t;
  if (t <= T.front()) return {r.x.front(), r.y.front(), r.z.front()};
  if (t >= T.back()) return {r.x.back(), r.y.back(), r.z.back()};
  const std::size_t j = static_cast<std::size_t>(std::upper_bound(T.begin(), T.end(), t) - T.begin());
  const double w = (t - T[j - 1]) / (T[j] - T[j - 1]);
  return Eigen::Vector3d(r.x[j - 1], r.y[j - 1], r.z[j - 1]) * (1 - w) +
         Eigen::Vector3d(r.x[j], r.y[j], r.z[j]) * w;
}

// Column index by name (-1 if absent); local so the picture code needs only the Table record.

// |p(t_i) - p_ref(t_i)| (m): the tracking error of Fig. 7(d), whose maximum is the detour of Fig. 7(c).
double tracking_error(const TrajectorySeries& s, std::size_t i) { return fg::tracking_error(s.position[i], s.reference[i]); }

std::string mm(double metres) {
  char b[48];
  std::snprintf(b, sizeof b, "%.1f mm", metres * 1e3);
  return b;
}
}  // namespace

TrajectorySeries series_from_table(const Table& safe, const std::string& name, const Reference& ref,
                                   const std::string& file) {
  for (const char* c : {"t", "x", "y", "z"})
    if (safe.column(c) < 0) throw InputError(file + ": header: missing column '" + c + "'");
  if (safe.rows.size() < 2)
    throw InputError(file + ": need at least 2 rows, got " + std::to_string(safe.rows.size()));
  const int vx = safe.column("vx"), vy = safe.column("vy"), vz = safe.column("vz");
  if ((vx >= 0 || vy >= 0 || vz >= 0) && !(vx >= 0 && vy >= 0 && vz >= 0))
    throw InputError(file + ": header: vx, vy, vz come together or not at all");
  const bool own_ref = safe.column("xr") >= 0 && safe.column("yr") >= 0 && safe.column("zr") >= 0;
  if (!own_ref && ref.t.empty())
    throw InputError(file + ": no xr,yr,zr columns and no reference trajectory to compare with");
  TrajectorySeries s;
  s.name = name;
  const int it = safe.column("t"), ix = safe.column("x"), iy = safe.column("y"), iz = safe.column("z");
  const int jx = safe.column("xr"), jy = safe.column("yr"), jz = safe.column("zr");
  for (std::size_t r = 0; r < safe.rows.size(); ++r) {
    const auto& row = safe.rows[r];
    if (row.size() != safe.columns.size())
      throw InputError(file + ": row " + std::to_string(r + 1) + ": expected " +
                       std::to_string(safe.columns.size()) + " fields, got " + std::to_string(row.size()));
    s.t.push_back(row[it]);
    s.position.emplace_back(row[ix], row[iy], row[iz]);
    s.reference.push_back(own_ref ? Eigen::Vector3d(row[jx], row[jy], row[jz]) : interpolate(ref, row[it]));
  }
  check_plot_range(s.position, file + ": row");
  check_plot_range(s.reference, file + ": reference at row");
  if (!(std::abs(s.t.front()) <= kMaxPlotTime && std::abs(s.t.back()) <= kMaxPlotTime))
    throw InputError(file + ": t spans " + format_double(s.t.front()) + " .. " + format_double(s.t.back()) +
                     " s, outside the plotting range (|t| <= " + format_double(kMaxPlotTime) + " s)");
  return s;
}

double detour_length(const TrajectorySeries& s) { return detour(s.position, s.reference).length; }

std::vector<std::pair<double, double>> trajectory_stops(const TrajectorySeries& s, double stop_speed, double stop_time) {
  std::vector<std::pair<double, double>> out;
  const std::size_t n = s.t.size();
  if (!(stop_time > 0) || n < 2) return out;
  auto slow = [&](std::size_t k) {
    const std::size_t a = k > 0 ? k - 1 : 0, b = std::min(k + 1, n - 1);
    const double dt = s.t[b] - s.t[a];
    return dt > 0 && (s.position[b] - s.position[a]).norm() / dt < stop_speed;
  };
  std::size_t k = 0;
  while (k < n) {
    if (!slow(k)) {
      ++k;
      continue;
    }
    std::size_t e = k;
    while (e + 1 < n && slow(e + 1)) ++e;
    if (s.t[e] - s.t[k] > stop_time) out.emplace_back(s.t[k], s.t[e]);
    k = e + 1;
  }
  return out;
}

namespace {
// The position of series s at time t (its first sample at or after t).
std::size_t sample_at(const TrajectorySeries& s, double t) {
  return static_cast<std::size_t>(std::lower_bound(s.t.begin(), s.t.end(), t) - s.t.begin());
}

void draw_stop_squares(cv::Mat& img, const PanelMap& p, const TrajectorySeries& s,
                       const std::vector<std::pair<double, double>>& stops, Color c) {
  cv::Mat roi = plot::panel_roi(img, p);
  for (const auto& [b_, e] : stops) {
    const std::size_t k = std::min(sample_at(s, b_), s.position.size() - 1);
    const cv::Point q = plot::to_roi(p, p.to_pixel(s.position[k]));
    cv::rectangle(roi, {q.x - 6, q.y - 6}, {q.x + 6, q.y + 6}, plot::cv_color(c), 2, cv::LINE_8);
    char b[48];
    std::snprintf(b, sizeof b, "still %.2f s", e - b_);
    plot::put_text(roi, b, q.x + 10, q.y - 8, 0.4, c);
  }
}
}  // namespace

namespace {

void check_inputs(const std::vector<SuperEllipsoid>& envelope, const Reference& ref,
                  const std::vector<TrajectorySeries>& safe, const PlotTrajectoriesOptions& opt) {
  if (opt.width < 600 || opt.height < 450)
    throw std::invalid_argument("plot_trajectories: picture must be at least 600 x 450 pixels");
  if (ref.t.empty() || ref.x.size() != ref.t.size() || ref.y.size() != ref.t.size() ||
      ref.z.size() != ref.t.size())
    throw std::invalid_argument("plot_trajectories: the reference needs t, x, y, z of one length >= 1");
  if (safe.empty()) throw std::invalid_argument("plot_trajectories: no safe trajectory given");
  for (const TrajectorySeries& s : safe)
    if (s.t.empty() || s.position.size() != s.t.size() || s.reference.size() != s.t.size())
      throw std::invalid_argument("plot_trajectories: series '" + s.name +
                                  "' is empty or has mismatched lengths");

  check_plot_range(ref_points(ref), "reference point");
  if (!(std::abs(ref.t.front()) <= kMaxPlotTime && std::abs(ref.t.back()) <= kMaxPlotTime))
    throw InputError("reference: t spans " + format_double(ref.t.front()) + " .. " + format_double(ref.t.back()) +
                     " s, outside the plotting range (|t| <= " + format_double(kMaxPlotTime) + " s)");
  for (const TrajectorySeries& s : safe) {
    check_plot_range(s.position, s.name + ": point");
    check_plot_range(s.reference, s.name + ": reference point");
    if (!(std::abs(s.t.front()) <= kMaxPlotTime && std::abs(s.t.back()) <= kMaxPlotTime))
      throw InputError(s.name + ": t outside the plotting range (|t| <= " + format_double(kMaxPlotTime) + " s)");
  }
  for (std::size_t i = 0; i < envelope.size(); ++i) {
    Eigen::Vector3d lo, hi;
    envelope[i].aabb(lo, hi);
    check_plot_range({lo, hi}, "super-ellipsoid " + std::to_string(i) + " bounding box corner");
  }
}

// The legend's entries: the reference, each method with its detour, the obstacles.
std::vector<plot::LegendEntry> legend_entries(const std::vector<SuperEllipsoid>& envelope,
                                              const std::vector<TrajectorySeries>& safe,
                                              const TrajectoryFigure& fig) {
  std::vector<plot::LegendEntry> entries{{"reference", kReference, plot::LegendEntry::dashed}};
  for (std::size_t i = 0; i < safe.size(); ++i)
    entries.push_back({safe[i].name + " (" + mm(fig.detour[i]) + ")", fig.colors[i], plot::LegendEntry::line});
  if (!envelope.empty()) entries.push_back({"super-ellipsoids", kObstacleFill, plot::LegendEntry::box});
  return entries;
}

// The layout: two columns of panels left of the legend, below the title. The legend column is
// 240 pixels, wider when an entry needs it (15 left, 12 right of the entries), at most half the
// picture.
struct Layout {
  int legend_w = 240, top = 75, cell_w = 0, cell_h = 0;
  Layout(const PlotTrajectoriesOptions& opt, int entries_w)
      : legend_w(std::clamp(entries_w + 27, 240, opt.width / 2)),
        cell_w((opt.width - legend_w) / 2),
        cell_h((opt.height - 75) / 2) {}
  cv::Rect area(int i) const {
    const cv::Rect cell((i % 2) * cell_w, top + (i / 2) * cell_h, cell_w, cell_h);
    return cv::Rect(cell.x + 90, cell.y + 32, cell.width - 110, cell.height - 95);
  }
};

// (a) 3-D view or (b) top view: the filled obstacles, the reference, the safe trajectories.
PanelMap draw_view(cv::Mat& img, const cv::Rect& area, int vi, const char* name, const char* title,
                   const Eigen::Matrix<double, 2, 3>& view, const std::vector<Eigen::Vector3d>& extent,
                   const std::vector<SuperEllipsoid>& envelope, const std::vector<Eigen::Vector3d>& refp,
                   const std::vector<TrajectorySeries>& safe, const std::vector<Color>& colors,
                   const std::vector<std::vector<std::pair<double, double>>>& stops) {
  double ulo, uhi, vlo, vhi;
  plot::view_range(extent, view, 0.06, 1e-3, &ulo, &uhi, &vlo, &vhi);
  PanelMap p = plot::make_panel(name, area, view, ulo, uhi, vlo, vhi, true);
  plot::AxisStyle st;
  st.title = title;
  st.ticks = vi == 1;
  st.u_scale = st.v_scale = 1000.0;
  if (vi == 1) {
    st.x_label = "x [mm]";
    st.y_label = "y [mm]";
  }
  plot::draw_axes(img, p, st);
  cv::Mat roi = plot::panel_roi(img, p);
  for (const SuperEllipsoid& se : envelope) {
    std::vector<cv::Point> hull;
    for (const Eigen::Vector2d& h : plot::silhouette(p, se)) hull.push_back(plot::to_roi(p, h));
    if (hull.size() >= 3) cv::fillConvexPoly(roi, hull, plot::cv_color(kObstacleFill), cv::LINE_8);
  }
  for (const SuperEllipsoid& se : envelope) plot::draw_outline(img, p, se, kObstacleLine, 1);
  plot::draw_polyline(img, p, refp, kReference, 2, true);
  for (std::size_t i = 0; i < safe.size(); ++i) plot::draw_polyline(img, p, safe[i].position, colors[i], 2, false);
  cv::circle(roi, plot::to_roi(p, p.to_pixel(refp.front())), 6, plot::cv_color(kReference), 2, cv::LINE_AA);
  for (std::size_t i = 0; i < safe.size(); ++i)
    plot::draw_marker(img, p, p.to_pixel(safe[i].position.back()), colors[i], 5);
  for (std::size_t i = 0; i < safe.size(); ++i) draw_stop_squares(img, p, safe[i], stops[i], colors[i]);
  plot::draw_scale_bar(img, p);
  plot::draw_triad(img, p);
  plot::draw_frame(img, p);
  return p;
}

// (c) detour length per method.
PanelMap draw_detour_panel(cv::Mat& img, const cv::Rect& area, const std::vector<TrajectorySeries>& safe,
                           const TrajectoryFigure& fig) {
  const double dmax = *std::max_element(fig.detour.begin(), fig.detour.end());
  PanelMap p = plot::make_panel("detour", area, plot::view_xy(), 0.0, static_cast<double>(safe.size()), 0.0,
                                dmax > 0 ? dmax * 1.18 : 1e-3, false);
  plot::AxisStyle st;
  st.title = "(c) Detour length max |p - p_ref|";
  st.y_label = "detour length [mm]";
  st.v_scale = 1000.0;
  st.u_ticks = false;
  plot::draw_axes(img, p, st);
  for (std::size_t i = 0; i < safe.size(); ++i) {
    const Eigen::Vector2d a = p.to_pixel(i + 0.15, fig.detour[i]), b = p.to_pixel(i + 0.85, 0.0);
    cv::rectangle(img, plot::round_pt(a), plot::round_pt(b), plot::cv_color(fig.colors[i]), cv::FILLED,
                  cv::LINE_8);
    const Eigen::Vector2d c = p.to_pixel(i + 0.5, fig.detour[i]);
    plot::put_text(img, mm(fig.detour[i]), static_cast<int>(c[0]), static_cast<int>(c[1]) - 8, 0.45, kAxis, 1);
    plot::put_text(img, safe[i].name, static_cast<int>(c[0]), p.y + p.height + 22, 0.5, kAxis, 1);
  }
  plot::draw_frame(img, p);
  return p;
}

// (d) tracking error over time.
PanelMap draw_error_panel(cv::Mat& img, const cv::Rect& area, const std::vector<TrajectorySeries>& safe,
                          const std::vector<Color>& colors,
                          const std::vector<std::vector<std::pair<double, double>>>& stops) {
  double t0 = safe[0].t.front(), t1 = safe[0].t.back(), emax = 0.0;
  std::vector<std::vector<Eigen::Vector3d>> curves(safe.size());
  for (std::size_t i = 0; i < safe.size(); ++i) {
    t0 = std::min(t0, safe[i].t.front());
    t1 = std::max(t1, safe[i].t.back());
    for (std::size_t k = 0; k < safe[i].t.size(); ++k) {
      const double e = tracking_error(safe[i], k);
      curves[i].emplace_back(safe[i].t[k], e, 0.0);
      emax = std::max(emax, e);
    }
  }
  if (!(t1 > t0)) t1 = t0 + 1.0;
  const double tpad = 0.02 * (t1 - t0);  // keeps the end markers off the frame
  t0 -= tpad;
  t1 += tpad;
  PanelMap p = plot::make_panel("error", area, plot::view_xy(), t0, t1, 0.0, emax > 0 ? emax * 1.1 : 1e-3, false);
  plot::AxisStyle st;
  st.title = "(d) Tracking error |p(t) - p_ref(t)|";
  st.x_label = "t [s]";
  st.y_label = "error [mm]";
  st.v_scale = 1000.0;
  plot::draw_axes(img, p, st);
  for (std::size_t i = 0; i < safe.size(); ++i)  // a band per stop, along the bottom, one row per series
    for (const auto& [b, e] : stops[i]) {
      const int c0 = static_cast<int>(std::lround(p.to_pixel(b, 0.0)[0])), c1 = static_cast<int>(std::lround(p.to_pixel(e, 0.0)[0]));
      const int y1 = p.y + p.height - 2 - 8 * static_cast<int>(i);
      cv::rectangle(img, {c0, y1 - 6}, {std::max(c1, c0 + 1), y1}, plot::cv_color(colors[i]), cv::FILLED, cv::LINE_8);
    }
  for (std::size_t i = 0; i < safe.size(); ++i) plot::draw_polyline(img, p, curves[i], colors[i], 2, false);
  for (std::size_t i = 0; i < safe.size(); ++i) plot::draw_marker(img, p, p.to_pixel(curves[i].back()), colors[i], 4);
  plot::draw_frame(img, p);
  return p;
}

// The legend and the title line with each method's detour.
void draw_legend_and_title(cv::Mat& img, const std::vector<SuperEllipsoid>& envelope,
                           const std::vector<TrajectorySeries>& safe, const TrajectoryFigure& fig,
                           const PlotTrajectoriesOptions& opt, const Layout& lay) {
  const std::vector<plot::LegendEntry> entries = legend_entries(envelope, safe, fig);
  const int x = opt.width - lay.legend_w + 15;
  int y = plot::draw_legend(img, x, lay.top + 20, "Trajectories", entries);
  plot::put_text(img, "disc: last sample", x, y + 16, 0.42, Color{70, 70, 70});
  plot::put_text(img, "ring: reference start", x, y + 36, 0.42, Color{70, 70, 70});
  bool any_stop = false;
  for (const auto& st : fig.stops) any_stop = any_stop || !st.empty();
  if (any_stop) {
    char b[96];
    std::snprintf(b, sizeof b, "square, (d) band: tip still");
    plot::put_text(img, b, x, y + 56, 0.42, Color{70, 70, 70});
    std::snprintf(b, sizeof b, "(< %g mm/s for > %g s)", opt.stop_speed * 1e3, opt.stop_time);
    plot::put_text(img, b, x, y + 76, 0.42, Color{70, 70, 70});
  }

  std::string sub = "detour length:";
  for (std::size_t i = 0; i < safe.size(); ++i) sub += (i ? ", " : " ") + safe[i].name + " " + mm(fig.detour[i]);
  plot::draw_figure_title(img, opt.title, sub);
}

}  // namespace

TrajectoryFigure plot_trajectories(const std::vector<SuperEllipsoid>& envelope, const Reference& ref,
                                   const std::vector<TrajectorySeries>& safe,
                                   const PlotTrajectoriesOptions& opt) {
  check_inputs(envelope, ref, safe, opt);
  TrajectoryFigure fig;
  for (std::size_t i = 0; i < safe.size(); ++i) {
    fig.detour.push_back(detour_length(safe[i]));
    fig.colors.push_back(method_color(safe[i].name, static_cast<int>(i), opt.method_colors));
    fig.stops.push_back(trajectory_stops(safe[i], opt.stop_speed, opt.stop_time));
  }
  const std::vector<Eigen::Vector3d> refp = ref_points(ref);
  std::vector<Eigen::Vector3d> extent = refp;
  for (const TrajectorySeries& s : safe) extent.insert(extent.end(), s.position.begin(), s.position.end());
  for (const SuperEllipsoid& se : envelope) {
    Eigen::Vector3d lo, hi;
    se.aabb(lo, hi);
    for (int k = 0; k < 8; ++k)
      extent.emplace_back(k & 1 ? hi[0] : lo[0], k & 2 ? hi[1] : lo[1], k & 4 ? hi[2] : lo[2]);
  }

  cv::Mat img = plot::new_canvas(opt.width, opt.height);
  const Layout lay(opt, plot::legend_width(legend_entries(envelope, safe, fig)));
  Eigen::Vector3d toward;
  const Eigen::Matrix<double, 2, 3> obl = plot::view_oblique(opt.azimuth_deg, opt.elevation_deg, &toward);
  fig.panels.push_back(draw_view(img, lay.area(0), 0, "3d", "(a) 3-D trajectories (oblique view)", obl, extent,
                                 envelope, refp, safe, fig.colors, fig.stops));
  fig.panels.push_back(draw_view(img, lay.area(1), 1, "top", "(b) Top view (XY)", plot::view_xy(), extent, envelope,
                                 refp, safe, fig.colors, fig.stops));
  fig.panels.push_back(draw_detour_panel(img, lay.area(2), safe, fig));
  fig.panels.push_back(draw_error_panel(img, lay.area(3), safe, fig.colors, fig.stops));
  draw_legend_and_title(img, envelope, safe, fig, opt, lay);
  fig.image = plot::to_image(img);
  return fig;
}

}  // namespace fg

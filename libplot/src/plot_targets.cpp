#include "plot/plot_targets.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "draw.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"

namespace fg {
namespace {
const Color kDistance{31, 119, 180};
const Color kDwell{255, 236, 170};
const Color kTolerance{214, 39, 40};
const Color kFirstWithin{148, 0, 211};
constexpr double kFloorMm = 1e-3;  // log axis floor: 1 um

double number(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_number())
    throw InputError(where + ": '" + key + "' missing or not a number");
  const double v = j[key].get<double>();
  if (!std::isfinite(v)) throw InputError(where + ": '" + key + "' is not finite");
  return v;
}
}  // namespace

std::vector<InspectionTarget> read_inspection_targets(const std::string& path) {
  const std::string name = display_name(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_all(path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(name + ": not a JSON report (" + std::string(e.what()) + ")");
  }
  if (!j.is_object() || !j.contains("task") || !j["task"].is_object() || !j["task"].contains("targets") ||
      !j["task"]["targets"].is_array())
    throw InputError(name + ": no task.targets (an fg-filter --report is needed)");
  const nlohmann::json& task = j["task"];
  const double tol = number(task, "goal_tolerance", name + ": task");
  if (!(tol > 0)) throw InputError(name + ": task.goal_tolerance must be > 0");
  std::vector<InspectionTarget> out;
  for (std::size_t i = 0; i < task["targets"].size(); ++i) {
    const nlohmann::json& e = task["targets"][i];
    const std::string where = name + ": task.targets[" + std::to_string(i) + "]";
    if (!e.is_object()) throw InputError(where + ": not an object");
    InspectionTarget t;
    t.id = static_cast<int>(number(e, "id", where));
    if (!e.contains("position") || !e["position"].is_array() || e["position"].size() != 3)
      throw InputError(where + ": 'position' must be 3 numbers");
    for (int k = 0; k < 3; ++k) {
      if (!e["position"][k].is_number()) throw InputError(where + ": 'position' must be 3 numbers");
      t.position[k] = e["position"][k].get<double>();
    }
    check_plot_range({t.position}, where + ": position");
    if (!e.contains("reached") || !e["reached"].is_boolean()) throw InputError(where + ": 'reached' missing");
    t.reached = e["reached"].get<bool>();
    if (e.contains("reason") && e["reason"].is_string()) t.reason = e["reason"].get<std::string>();
    t.first_within_t = number(e, "first_within_t", where);
    t.dwell = number(e, "dwell", where);
    if (e.contains("dwell_held")) t.dwell_held = number(e, "dwell_held", where);
    if (e.contains("closest_distance")) t.closest = number(e, "closest_distance", where);
    if (e.contains("closest_t")) t.closest_t = number(e, "closest_t", where);
    t.tolerance = tol;
    if (j.contains("retime") && j["retime"].is_object() && j["retime"].contains("runs") &&
        j["retime"]["runs"].is_number())
      t.retime_runs = j["retime"]["runs"].get<int>();
    out.push_back(t);
  }
  if (out.empty()) throw InputError(name + ": task.targets is empty");
  return out;
}

void locate_dwells(std::vector<InspectionTarget>& targets, const Table& safe, const std::string& file) {
  const int it = safe.column("t"), jx = safe.column("xr"), jy = safe.column("yr"), jz = safe.column("zr");
  if (it < 0) throw InputError(file + ": header: missing column 't'");
  if (jx < 0 || jy < 0 || jz < 0)
    throw InputError(file +
                     ": header: no xr,yr,zr columns (the dwells are where the reference stands at a target)");
  for (InspectionTarget& tg : targets) {
    double best = std::numeric_limits<double>::infinity();
    std::size_t r = 0;
    while (r < safe.rows.size()) {
      auto at = [&](std::size_t k) {
        const auto& row = safe.rows[k];
        return (Eigen::Vector3d(row[jx], row[jy], row[jz]) - tg.position).norm() <= 1e-9;
      };
      if (!at(r)) {
        ++r;
        continue;
      }
      std::size_t e = r;
      while (e + 1 < safe.rows.size() && at(e + 1)) ++e;
      const double b = safe.rows[r][it], f = safe.rows[e][it];
      if (std::abs((f - b) - tg.dwell) < best) {
        best = std::abs((f - b) - tg.dwell);
        tg.dwell_begin = b;
        tg.dwell_end = f;
      }
      r = e + 1;
    }
    if (!std::isfinite(best))
      throw InputError(file + ": the reference never stands at target " + std::to_string(tg.id) +
                       "'s position (a report of another run?)");
  }
}

void dwells_from_reference(std::vector<InspectionTarget>& targets, const Reference& ref,
                           const std::string& file) {
  if (ref.target.empty()) throw InputError(file + ": header: no target column");
  for (InspectionTarget& tg : targets) {
    if (tg.retime_runs != 1)
      throw InputError(file + ": the run was re-timed (" + std::to_string(tg.retime_runs) +
                       " runs): its clock is not the reference's (leave out --reference)");
    double b = NAN, e = NAN;
    for (std::size_t i = 0; i < ref.target.size(); ++i)
      if (ref.target[i] == tg.id) {
        if (std::isnan(b)) b = ref.t[i];
        e = ref.t[i];
      }
    if (std::isnan(b)) throw InputError(file + ": no rows of target " + std::to_string(tg.id));
    tg.dwell_begin = b;
    tg.dwell_end = e;
    tg.dwell_exact = true;
  }
}

const InspectionTarget& target_by_id(const std::vector<InspectionTarget>& targets, int id,
                                     const std::string& report) {
  std::string ids;
  for (const InspectionTarget& t : targets) {
    if (t.id == id) return t;
    ids += (ids.empty() ? "" : ", ") + std::to_string(t.id);
  }
  throw InputError(report + ": no target " + std::to_string(id) + " (its targets: " + ids + ")");
}

namespace {

std::string outcome(const InspectionTarget& t) {
  char b[256];
  if (t.reached)
    std::snprintf(b, sizeof b, "reached: within %g mm from t = %.3f s, the whole dwell", t.tolerance * 1e3,
                  t.first_within_t);
  else
    std::snprintf(b, sizeof b, "missed: %s (held %.3g of %.3g s; closest %.3g mm at t = %.3f s)",
                  t.reason.empty() ? "no reason given" : t.reason.c_str(), t.dwell_held, t.dwell,
                  t.closest * 1e3, t.closest_t);
  return b;
}

// Log ticks in mm: 1, 2, 5 x 10^k inside the panel (labels "0.01", "0.5", "20").
void draw_log_mm_ticks(cv::Mat& img, const PanelMap& p) {
  for (int k = static_cast<int>(std::floor(p.v_lo)); k <= static_cast<int>(std::ceil(p.v_hi)); ++k)
    for (int m : {1, 2, 5}) {
      const double lv = k + std::log10(static_cast<double>(m));
      if (lv < p.v_lo - 1e-9 || lv > p.v_hi + 1e-9) continue;
      const int row = static_cast<int>(std::lround(p.to_pixel(p.u_lo, std::pow(10.0, lv))[1]));
      cv::line(img, {p.x + 1, row}, {p.x + p.width - 1, row}, plot::cv_color(Color{228, 228, 228}), 1,
               cv::LINE_8);
      cv::line(img, {p.x - 5, row}, {p.x, row}, plot::cv_color(kAxis), 1, cv::LINE_8);
      char b[32];
      std::snprintf(b, sizeof b, "%g", m * std::pow(10.0, k));
      plot::put_text(img, b, p.x - 8, row + 5, 0.42, kAxis, 2);
    }
}

PanelMap draw_target_panel(cv::Mat& img, const cv::Rect& area, const std::vector<double>& t,
                           const std::vector<double>& d_mm, const InspectionTarget& tg,
                           const PlotTargetsOptions& opt, bool last) {
  const double dmax = *std::max_element(d_mm.begin(), d_mm.end());
  const double tol_mm = tg.tolerance * 1e3;
  double vlo, vhi;
  if (opt.log_distance) {
    const double dmin = std::max(kFloorMm, *std::min_element(d_mm.begin(), d_mm.end()));
    vlo = std::floor(std::log10(std::min(dmin, tol_mm)) - 0.05);
    vhi = std::log10(std::max({dmax, tol_mm, kFloorMm * 10})) + 0.15;
  } else {
    vlo = 0.0;
    vhi = std::max(dmax, tol_mm) * 1.08;
  }
  const double span = t.back() - t.front(), pad = 0.01 * span;
  PanelMap p = plot::make_panel("target" + std::to_string(tg.id), area, plot::view_xy(), t.front() - pad,
                                t.back() + pad, vlo, vhi, false, opt.log_distance);
  cv::Mat roi = plot::panel_roi(img, p);
  if (std::isfinite(tg.dwell_begin)) {  // the dwell, shaded first
    const double v_any = opt.log_distance ? 1.0 : 0.0;
    const int c0 = static_cast<int>(std::lround(p.to_pixel(tg.dwell_begin, v_any)[0]));
    const int c1 = std::max(c0 + 1, static_cast<int>(std::lround(p.to_pixel(tg.dwell_end, v_any)[0])));
    cv::rectangle(img, {c0, p.y + 1}, {c1, p.y + p.height - 1}, plot::cv_color(kDwell), cv::FILLED,
                  cv::LINE_8);
  }
  plot::AxisStyle st;
  char title[160];
  std::snprintf(title, sizeof title, "target %d at (%.1f, %.1f, %.1f) mm", tg.id, tg.position.x() * 1e3,
                tg.position.y() * 1e3, tg.position.z() * 1e3);
  st.y_label = "distance [mm]";
  if (last) st.x_label = "t [s]";
  st.v_ticks = !opt.log_distance;
  plot::draw_axes(img, p, st);
  if (opt.log_distance) draw_log_mm_ticks(img, p);  // labels in mm, not draw_axes' 1e0 form
  auto vv = [&](double mm) { return opt.log_distance ? std::max(mm, kFloorMm) : mm; };
  std::vector<cv::Point> curve;
  for (std::size_t k = 0; k < t.size(); ++k) curve.push_back(plot::to_roi(p, p.to_pixel(t[k], vv(d_mm[k]))));
  cv::polylines(roi, std::vector<std::vector<cv::Point>>{curve}, false, plot::cv_color(kDistance), 2,
                cv::LINE_8);
  const int tol_row = static_cast<int>(std::lround(p.to_pixel(t.front(), vv(tol_mm))[1]));
  for (int c = p.x + 1; c < p.x + p.width; c += 12)
    cv::line(img, {c, tol_row}, {std::min(c + 7, p.x + p.width - 1), tol_row}, plot::cv_color(kTolerance), 1,
             cv::LINE_8);
  if (tg.first_within_t >= 0)
    plot::draw_marker(img, p, p.to_pixel(tg.first_within_t, vv(tol_mm)), kFirstWithin, 5);
  // The title, then the outcome in green (reached) or red (missed), above the panel.
  plot::put_text(img, title, p.x, p.y - 10, 0.58, kAxis);
  plot::put_text(img, outcome(tg), p.x + plot::text_width(title, 0.58) + 24, p.y - 10, 0.48,
                 tg.reached ? Color{0, 120, 0} : kTolerance, 0, 1);
  plot::draw_frame(img, p);
  return p;
}

}  // namespace

Figure plot_targets(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& tip,
                    const std::vector<InspectionTarget>& targets, const PlotTargetsOptions& opt) {
  if (opt.width < 600 || opt.width > 8192 || opt.panel_height < 120 || opt.panel_height > 4096)
    throw std::invalid_argument("plot_targets: width 600..8192, panel_height 120..4096 pixels");
  if (t.size() < 2 || tip.size() != t.size())
    throw std::invalid_argument("plot_targets: t and tip: >= 2, one length");
  if (targets.empty() || targets.size() > 64) throw std::invalid_argument("plot_targets: 1 to 64 targets");
  if (!(t.back() > t.front())) throw std::invalid_argument("plot_targets: t must increase");
  const int top = 120, gap = 62, bottom = 60;
  const int n = static_cast<int>(targets.size());
  const int height = top + n * opt.panel_height + (n - 1) * gap + bottom;
  cv::Mat img = plot::new_canvas(opt.width, height);
  Figure fig;
  for (int i = 0; i < n; ++i) {
    std::vector<double> d(t.size());
    for (std::size_t k = 0; k < t.size(); ++k) d[k] = (tip[k] - targets[i].position).norm() * 1e3;
    const cv::Rect area(100, top + i * (opt.panel_height + gap), opt.width - 130, opt.panel_height);
    fig.panels.push_back(draw_target_panel(img, area, t, d, targets[i], opt, i + 1 == n));
  }
  const std::vector<plot::LegendEntry> entries{
      {"distance |tip - target|", kDistance, plot::LegendEntry::line},
      {"tolerance (task.goal_tolerance)", kTolerance, plot::LegendEntry::dashed},
      {targets.front().dwell_exact ? "dwell (the target's rows)"
                                   : "the reference stands at the target (the dwell within)",
       kDwell, plot::LegendEntry::box},
      {"first within the tolerance", kFirstWithin, plot::LegendEntry::box}};
  int lx = 100;
  for (const plot::LegendEntry& e : entries) {
    plot::draw_legend(img, lx, 70, "", {e});
    lx += plot::legend_width({e}) + 28;
  }
  int reached = 0;
  for (const InspectionTarget& tg : targets) reached += tg.reached ? 1 : 0;
  plot::draw_figure_title(img, opt.title,
                          std::to_string(reached) + " of " + std::to_string(n) + " targets reached; " +
                              (opt.log_distance ? "log" : "linear") + " distance axis");
  fig.image = plot::to_image(img);
  return fig;
}

}  // namespace fg

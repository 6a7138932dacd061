#include "plot/plot_arm.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "draw.hpp"
#include "ortho_render.hpp"

namespace fg {
namespace {
const Color kPathAhead{185, 185, 185};
const Color kPathDone{40, 40, 40};
constexpr int kViews = 4;  // oblique (whole arm), then close-ups: oblique, top, front

void check_arm_inputs(const std::vector<Eigen::Vector3d>& path, const std::vector<ArmPose>& poses,
                      const PlotArmOptions& opt) {
  if (opt.frame_width < 120 || opt.frame_height < 100 || opt.frame_width > 4096 || opt.frame_height > 4096)
    throw std::invalid_argument("plot_arm: panels must be 120 x 100 .. 4096 x 4096 pixels");
  if (!(opt.envelope_alpha >= 0.0 && opt.envelope_alpha <= 1.0))
    throw std::invalid_argument("plot_arm: envelope_alpha must be in [0, 1]");
  if (path.empty()) throw std::invalid_argument("plot_arm: empty tip path");
  if (poses.empty() || poses.size() > 12) throw std::invalid_argument("plot_arm: 1 to 12 poses needed");
  for (const ArmPose& p : poses) {
    if (p.bodies.empty()) throw std::invalid_argument("plot_arm: a pose without capsules");
    if (p.row >= path.size()) throw std::invalid_argument("plot_arm: a pose's row is beyond the path");
    for (const Capsule& c : p.bodies)
      if (!(c.radius >= 0) || !c.a.allFinite() || !c.b.allFinite())
        throw std::invalid_argument("plot_arm: capsule '" + c.name + "' is not finite or has a negative radius");
  }
}

// The envelope's axis-aligned boxes (two corners each), for an extent.
void add_box_corners(const std::vector<SuperEllipsoid>& envelope, std::vector<Eigen::Vector3d>& pts) {
  for (const SuperEllipsoid& se : envelope) {
    Eigen::Vector3d lo, hi;
    se.aabb(lo, hi);
    pts.push_back(lo);
    pts.push_back(hi);
  }
}

// Everything that is drawn, as points for the panels' common extent.
std::vector<Eigen::Vector3d> scene_points(const std::vector<SuperEllipsoid>& envelope,
                                          const std::vector<Eigen::Vector3d>& path,
                                          const std::vector<ArmPose>& poses) {
  std::vector<Eigen::Vector3d> pts = path;
  add_box_corners(envelope, pts);
  for (const ArmPose& p : poses)
    for (const Capsule& c : p.bodies)
      for (const Eigen::Vector3d& e : {c.a, c.b})
        for (int k = 0; k < 3; ++k) {
          pts.push_back(e + c.radius * Eigen::Vector3d::Unit(k));
          pts.push_back(e - c.radius * Eigen::Vector3d::Unit(k));
        }
  return pts;
}

// The close-ups' extent: the envelope and the tip path (with no envelope: the path and the tool).
std::vector<Eigen::Vector3d> close_up_points(const std::vector<SuperEllipsoid>& envelope,
                                             const std::vector<Eigen::Vector3d>& path,
                                             const std::vector<ArmPose>& poses) {
  std::vector<Eigen::Vector3d> pts = path;
  add_box_corners(envelope, pts);
  if (envelope.empty())
    for (const ArmPose& p : poses)
      for (const Capsule& c : p.bodies)
        if (c.name == "tool") pts.insert(pts.end(), {c.a, c.b});
  return pts;
}

std::string pose_label(const ArmPose& p) {
  char b[160];
  if (std::isfinite(p.h_body_min)) {
    const std::string who = p.nearest_body >= 0 && static_cast<std::size_t>(p.nearest_body) < p.bodies.size()
                                ? " (" + p.bodies[static_cast<std::size_t>(p.nearest_body)].name + ")"
                                : "";
    std::snprintf(b, sizeof b, "body sigma min %.3g%s", p.h_body_min, who.c_str());
    return b;
  }
  return "";
}

// One panel: the ray-cast arm under the envelope, then the path and the tip on top.
void draw_arm_panel(cv::Mat& img, const PanelMap& p, const std::vector<SuperEllipsoid>& envelope,
                    const std::vector<Eigen::Vector3d>& path, const ArmPose& pose, const PlotArmOptions& opt,
                    bool first, const TriangleMesh* mesh) {
  std::vector<plot::ShadedCapsule> caps;
  for (const Capsule& c : pose.bodies) caps.push_back({c, c.name == "tool" ? opt.tool_color : opt.link_color});
  plot::render_ortho(img, p, envelope, caps, opt.envelope_color, opt.envelope_alpha, mesh);
  plot::draw_polyline(img, p, path, kPathAhead, 1, false);
  const std::vector<Eigen::Vector3d> done(path.begin(), path.begin() + static_cast<std::ptrdiff_t>(pose.row) + 1);
  plot::draw_polyline(img, p, done, kPathDone, 2, false);
  plot::draw_marker(img, p, p.to_pixel(path[pose.row]), kPathDone, 3);
  if (first) {
    plot::draw_scale_bar(img, p);
    plot::draw_triad(img, p);
  }
  plot::draw_frame(img, p);
}

}  // namespace

void view_from_eye(const Eigen::Vector3d& eye, const Eigen::Vector3d& look_at, double& az, double& el) {
  const Eigen::Vector3d d = eye - look_at;
  if (!d.allFinite() || !(d.norm() > 1e-12)) throw std::invalid_argument("view_from_eye: eye and look_at must differ");
  az = std::atan2(d.y(), d.x()) * 180.0 / 3.14159265358979323846;
  el = std::asin(std::clamp(d.z() / d.norm(), -1.0, 1.0)) * 180.0 / 3.14159265358979323846;
}

Figure plot_arm(const std::vector<SuperEllipsoid>& envelope, const std::vector<Eigen::Vector3d>& path,
                const std::vector<ArmPose>& poses, const PlotArmOptions& opt, const TriangleMesh* mesh) {
  check_arm_inputs(path, poses, opt);
  const int n = static_cast<int>(poses.size()), fw = opt.frame_width, fh = opt.frame_height;
  const int gap = 16, top = 75, row_title = 24, label_h = 44, legend_h = 40;
  std::vector<plot::LegendEntry> entries{{"endoscope (tool capsule)", opt.tool_color, plot::LegendEntry::box},
                                         {"links 1-7 (capsules)", opt.link_color, plot::LegendEntry::box},
                                         {"envelope (see-through)", opt.envelope_color, plot::LegendEntry::box},
                                         {"tip path, travelled", kPathDone, plot::LegendEntry::line},
                                         {"tip path, ahead", kPathAhead, plot::LegendEntry::line}};
  if (envelope.empty()) entries.erase(entries.begin() + 2);
  if (mesh) entries.push_back({"blade mesh", plot::kOrthoMeshColor, plot::LegendEntry::box});
  int legend_w = 0;
  for (const plot::LegendEntry& e : entries) legend_w += plot::legend_width({e}) + 30;
  const int width = std::max({gap + n * (fw + gap), 2 * gap + legend_w, 40 + plot::text_width(opt.title, 0.85, 2)});
  const int height = top + kViews * (row_title + fh + label_h) + legend_h;
  cv::Mat img = plot::new_canvas(width, height);
  const std::vector<Eigen::Vector3d> whole = scene_points(envelope, path, poses),
                                     close = close_up_points(envelope, path, poses);
  const Eigen::Matrix<double, 2, 3> oblique = plot::view_oblique(opt.azimuth_deg, opt.elevation_deg, nullptr);
  const Eigen::Matrix<double, 2, 3> views[kViews] = {oblique, oblique, plot::view_xy(), plot::view_xz()};
  const char* names[kViews] = {"oblique", "close", "top", "front"};
  char rt[kViews][128];
  std::snprintf(rt[0], sizeof rt[0], "(a) the whole arm, oblique view (azimuth %g, elevation %g deg)",
                opt.azimuth_deg, opt.elevation_deg);
  std::snprintf(rt[1], sizeof rt[1], "(b) close-up on the envelope, the same view");
  std::snprintf(rt[2], sizeof rt[2], "(c) close-up, top view (XY, looking down)");
  std::snprintf(rt[3], sizeof rt[3], "(d) close-up, front view (XZ, looking along +y)");
  const int x0 = (width - (n * (fw + gap) - gap)) / 2;
  Figure fig;
  for (int v = 0; v < kViews; ++v) {
    double ulo, uhi, vlo, vhi;
    plot::view_range(v == 0 ? whole : close, views[v], v == 0 ? 0.04 : 0.12, 1e-3, &ulo, &uhi, &vlo, &vhi);
    const int y = top + v * (row_title + fh + label_h) + row_title;
    plot::put_text(img, rt[v], x0, y - 8, 0.5, kAxis);
    for (int i = 0; i < n; ++i) {
      const cv::Rect area(x0 + i * (fw + gap), y, fw, fh);
      PanelMap p = plot::make_panel(names[v] + std::to_string(i), area, views[v], ulo, uhi, vlo, vhi, true);
      draw_arm_panel(img, p, envelope, path, poses[i], opt, i == 0, mesh);
      char tl[64];
      std::snprintf(tl, sizeof tl, "t = %.3g s", poses[i].t);
      plot::put_text(img, tl, area.x + fw / 2, y + fh + 18, 0.5, kAxis, 1);
      plot::put_text(img, pose_label(poses[i]), area.x + fw / 2, y + fh + 36, 0.42, Color{70, 70, 70}, 1);
      fig.panels.push_back(p);
    }
  }
  int lx = std::min(x0, (width - legend_w) / 2);
  for (const plot::LegendEntry& e : entries) {
    plot::draw_legend(img, lx, height - legend_h + 8, "", {e});
    lx += plot::legend_width({e}) + 30;
  }
  plot::draw_figure_title(img, opt.title,
                          std::to_string(n) + " instants; capsule radii as the filter guards them; "
                                              "sigma < 0 would mean a body part inside the envelope");
  fig.image = plot::to_image(img);
  return fig;
}

}  // namespace fg

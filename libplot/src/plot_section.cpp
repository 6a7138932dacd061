#include "plot/plot_section.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "draw.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"
#include "geometry/closest_points.hpp"

namespace fg {
namespace {
using Segment = std::pair<Eigen::Vector3d, Eigen::Vector3d>;
const Color kGapToMesh{0, 130, 0};
const Color kGapToEnvelope{30, 80, 200};
const Color kEnvelopeFill{205, 222, 245};
const Color kEnvelopeEdge{70, 100, 160};

double point_axis_distance(const Capsule& c, const Eigen::Vector3d& x, Eigen::Vector3d* on_axis = nullptr) {
  const Eigen::Vector3d ba = c.b - c.a;
  const double l2 = ba.squaredNorm();
  const double s = l2 > 0 ? std::clamp((x - c.a).dot(ba) / l2, 0.0, 1.0) : 0.0;
  const Eigen::Vector3d a = c.a + s * ba;
  if (on_axis) *on_axis = a;
  return (x - a).norm();
}

// The envelope and the shaft on the pixel grid: fills, boundaries; the envelope's boundary pixel
// nearest the shaft.
struct Raster {
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best_point = Eigen::Vector3d::Zero();
};
Raster raster_sections(cv::Mat& img, const PanelMap& p, const SectionPlane& pl,
                       const std::vector<SuperEllipsoid>& envelope, const Capsule& shaft) {
  const int W = p.width, H = p.height;
  auto world = [&](int c, int r) {
    const double u = p.u_lo + (p.u_hi - p.u_lo) * (c + 0.5) / W,
                 v = p.v_hi - (p.v_hi - p.v_lo) * (r + 0.5) / H;
    return Eigen::Vector3d(u * pl.u_axis + v * pl.v_axis + pl.normal * pl.normal.dot(pl.origin));
  };
  Raster out;
  std::vector<std::uint8_t> inside(static_cast<std::size_t>(W) * H);
  auto paint = [&](int c, int r, Color col) {
    img.at<cv::Vec3b>(p.y + r, p.x + c) = cv::Vec3b(col.b, col.g, col.r);
  };
  for (std::size_t i = 0; i < envelope.size(); ++i) {
    const SuperEllipsoid& se = envelope[i];
    // Skip a super-ellipsoid the plane does not cut (its support on both sides of the plane).
    const double off = pl.normal.dot(pl.origin);
    if (se.support(pl.normal) < off || -se.support(-pl.normal) > off) continue;
    bool any = false;
    for (int r = 0; r < H; ++r)
      for (int c = 0; c < W; ++c) {
        const bool in = se.sigma(world(c, r)) <= 0.0;
        inside[static_cast<std::size_t>(r) * W + c] = in;
        any = any || in;
      }
    if (!any) continue;
    const Color fill = kEnvelopeFill, edge = kEnvelopeEdge;
    for (int r = 0; r < H; ++r)
      for (int c = 0; c < W; ++c) {
        if (!inside[static_cast<std::size_t>(r) * W + c]) continue;
        auto out_at = [&](int cc, int rr) {
          return cc < 0 || rr < 0 || cc >= W || rr >= H ? false
                                                        : !inside[static_cast<std::size_t>(rr) * W + cc];
        };
        const bool edge_px = out_at(c - 1, r) || out_at(c + 1, r) || out_at(c, r - 1) || out_at(c, r + 1);
        if (edge_px) {
          const Eigen::Vector3d x = world(c, r);
          const double d = point_axis_distance(shaft, x) - shaft.radius;
          if (d < out.best) {
            out.best = d;
            out.best_point = x;
          }
        }
        const cv::Vec3b& now = img.at<cv::Vec3b>(p.y + r, p.x + c);
        if (edge_px)
          paint(c, r, edge);
        else if (now == cv::Vec3b(255, 255, 255))
          paint(c, r, fill);
      }
  }
  const Color shaft_edge{150, 70, 0};
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) {
      if (point_axis_distance(shaft, world(c, r)) > shaft.radius) continue;
      bool edge_px = false;
      for (const auto& [dc, dr] : {std::pair{-1, 0}, {1, 0}, {0, -1}, {0, 1}})
        edge_px = edge_px || point_axis_distance(shaft, world(c + dc, r + dr)) > shaft.radius;
      paint(c, r, edge_px ? shaft_edge : kShaftColor);
    }
  return out;
}

std::string mm_text(double m) {
  char b[64];
  if (m < 0)
    std::snprintf(b, sizeof b, "overlap (%.2f mm)", m * 1e3);
  else
    std::snprintf(b, sizeof b, "%.2f mm", m * 1e3);
  return b;
}

void draw_gap(cv::Mat& img, const PanelMap& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b, Color c,
              const std::string& label, int row) {
  plot::draw_polyline(img, p, {a, b}, c, 2, true);
  plot::draw_marker(img, p, p.to_pixel(b), c, 3);
  plot::put_text(img, label, p.x + 12, p.y + row, 0.5, c, 0, 1);
}

}  // namespace

SectionPlane section_plane(const Eigen::Vector3d& origin, const Eigen::Vector3d& normal) {
  if (!(normal.allFinite() && normal.norm() > 1e-12) || !origin.allFinite())
    throw std::invalid_argument("section_plane: the normal must be finite and non-zero");
  SectionPlane pl;
  pl.origin = origin;
  pl.normal = normal.normalized();
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(pl.normal[i]) < std::abs(pl.normal[k])) k = i;
  const Eigen::Vector3d a = Eigen::Vector3d::Unit(k);
  pl.u_axis = (a - a.dot(pl.normal) * pl.normal).normalized();
  pl.v_axis = pl.u_axis.cross(pl.normal);
  return pl;
}

std::vector<Segment> mesh_section(const TriangleMesh& mesh, const SectionPlane& pl) {
  std::vector<Segment> out;
  for (const Eigen::Vector3i& f : mesh.triangles) {
    Eigen::Vector3d v[3];
    double d[3];
    for (int k = 0; k < 3; ++k) {
      v[k] = mesh.vertices[f[k]];
      d[k] = pl.normal.dot(v[k] - pl.origin);
      if (d[k] == 0.0) d[k] = 1e-300;  // on the plane: counted on the positive side
    }
    std::vector<Eigen::Vector3d> cut;
    for (int k = 0; k < 3; ++k) {
      const int j = (k + 1) % 3;
      if ((d[k] < 0) != (d[j] < 0)) cut.push_back(v[k] + (v[j] - v[k]) * (d[k] / (d[k] - d[j])));
    }
    if (cut.size() == 2) out.emplace_back(cut[0], cut[1]);
  }
  return out;
}

SectionPose section_pose(const Table& safe, double t, const ArmKinematics& kinematics,
                         const std::string& file, double tool_length, double tool_radius,
                         const Eigen::Vector3d& fallback_axis) {
  for (const char* c : {"t", "x", "y", "z"})
    if (safe.column(c) < 0) throw InputError(file + ": header: missing column '" + c + "'");
  if (safe.rows.size() < 2) throw InputError(file + ": need at least 2 rows");
  const int it = safe.column("t");
  std::size_t best = 0;
  for (std::size_t r = 0; r < safe.rows.size(); ++r) {
    if (safe.rows[r].size() != safe.columns.size())
      throw InputError(file + ": row " + std::to_string(r + 1) + ": wrong field count");
    if (std::abs(safe.rows[r][it] - t) < std::abs(safe.rows[best][it] - t)) best = r;
  }
  const double t0 = safe.rows.front()[it], t1 = safe.rows.back()[it],
               step = (t1 - t0) / (safe.rows.size() - 1);
  if (!(t >= t0 - step && t <= t1 + step))
    throw InputError(file + ": t = " + format_double(t) + " s is outside the rows' span " +
                     format_double(t0) + " .. " + format_double(t1) + " s");
  SectionPose sp;
  sp.row = best;
  sp.t = safe.rows[best][it];
  if (kinematics && joint_columns(safe) > 0) {
    const ArmPose pose = arm_poses(safe, 1, kinematics, file, TimeWindow{sp.t, sp.t}).front();
    auto tool = std::find_if(pose.bodies.begin(), pose.bodies.end(),
                             [](const Capsule& c) { return c.name == "tool"; });
    if (tool == pose.bodies.end()) throw InputError(file + ": the kinematics has no capsule named 'tool'");
    sp.tip = pose.tip;
    sp.axis = pose.tool_axes.col(2).normalized();
    sp.shaft = *tool;
    sp.from_q = true;
    return sp;
  }
  const std::vector<Eigen::Vector3d> path = tip_path(safe, file);
  sp.tip = path[best];
  Eigen::Vector3d v;
  if (safe.has("vx") && safe.has("vy") && safe.has("vz"))
    v = Eigen::Vector3d(safe.rows[best][safe.column("vx")], safe.rows[best][safe.column("vy")],
                        safe.rows[best][safe.column("vz")]);
  else
    v = path[std::min(best + 1, path.size() - 1)] - path[best > 0 ? best - 1 : 0];
  if (!(v.norm() > 1e-12) || !v.allFinite()) v = fallback_axis;
  if (!(v.norm() > 1e-12) || !v.allFinite())
    throw InputError(file + ": row " + std::to_string(best + 1) +
                     ": the tip stands still and there are no q columns: "
                     "no tool axis (give --normal)");
  sp.axis = v.normalized();
  sp.shaft = Capsule{"tool", sp.tip - tool_length * sp.axis, sp.tip, tool_radius};
  return sp;
}

SectionFigure plot_section(const TriangleMesh& mesh, const std::vector<SuperEllipsoid>& envelope,
                           const SectionPlane& pl, const Capsule& shaft, const PlotSectionOptions& opt) {
  if (!(opt.half_width > 0 && opt.half_width <= 10.0))
    throw std::invalid_argument("plot_section: half_width in (0, 10] m");
  if (opt.size < 200 || opt.size > 4096) throw std::invalid_argument("plot_section: size 200..4096 pixels");
  const std::vector<Segment> segs = mesh_section(mesh, pl);
  if (segs.empty())
    throw InputError("the plane through the tip (normal " + format_double(pl.normal.x()) + "," +
                     format_double(pl.normal.y()) + "," + format_double(pl.normal.z()) + ") misses the mesh");
  const int S = opt.size, left = 95, top = 90, legend_h = 130;
  cv::Mat img = plot::new_canvas(std::max(left + S + 40, 40 + plot::text_width(opt.title, 0.85, 2)),
                                 top + S + 70 + legend_h);
  Eigen::Matrix<double, 2, 3> view;
  view.row(0) = pl.u_axis.transpose();
  view.row(1) = pl.v_axis.transpose();
  const Eigen::Vector2d o = view * pl.origin;
  SectionFigure fig;
  PanelMap p = plot::make_panel("section", cv::Rect(left, top, S, S), view, o[0] - opt.half_width,
                                o[0] + opt.half_width, o[1] - opt.half_width, o[1] + opt.half_width, true);
  plot::AxisStyle st;
  st.x_label = "u [mm] (from the tip)";
  st.y_label = "v [mm] (from the tip)";
  st.u_scale = st.v_scale = 1000.0;
  // Ticks from the tip: draw them on a panel of the same pixels whose coordinates start at the tip.
  PanelMap rel = p;
  rel.u_lo -= o[0], rel.u_hi -= o[0], rel.v_lo -= o[1], rel.v_hi -= o[1];
  plot::draw_axes(img, rel, st);
  const Raster ras = raster_sections(img, p, pl, envelope, shaft);
  cv::Mat roi = plot::panel_roi(img, p);
  double best_mesh = std::numeric_limits<double>::infinity();
  Eigen::Vector3d mesh_pt = pl.origin, shaft_pt = pl.origin;
  for (const Segment& s : segs) {
    const Eigen::Vector2d a = p.to_pixel(s.first), b = p.to_pixel(s.second);
    const bool in = std::max(a[0], b[0]) >= p.x && std::min(a[0], b[0]) <= p.x + p.width &&
                    std::max(a[1], b[1]) >= p.y && std::min(a[1], b[1]) <= p.y + p.height;
    if (!in) continue;
    ++fig.mesh_segments;
    cv::line(roi, plot::to_roi(p, a), plot::to_roi(p, b), plot::cv_color(kMeshSectionColor), 2, cv::LINE_8);
    Eigen::Vector3d cs, cq;
    const double d = closest_segment_segment(s.first, s.second, shaft.a, shaft.b, cs, cq) - shaft.radius;
    if (d < best_mesh) {
      best_mesh = d;
      mesh_pt = cs;
      const Eigen::Vector3d dir = cs - cq;
      shaft_pt =
          cq + (dir.norm() > 0 ? Eigen::Vector3d(dir.normalized() * shaft.radius) : Eigen::Vector3d::Zero());
    }
  }
  if (fig.mesh_segments == 0)
    throw InputError("the plane through the tip cuts the mesh, but none of it within --half-width " +
                     format_double(opt.half_width) + " m of the tip");
  fig.shaft_to_mesh = best_mesh;
  draw_gap(img, p, shaft_pt, mesh_pt, kGapToMesh, "shaft to mesh section: " + mm_text(best_mesh), 24);
  if (std::isfinite(ras.best)) {
    fig.shaft_to_envelope = ras.best;
    Eigen::Vector3d on_axis;
    point_axis_distance(shaft, ras.best_point, &on_axis);
    const Eigen::Vector3d dir = ras.best_point - on_axis;
    const Eigen::Vector3d sp = on_axis + (dir.norm() > 0 ? Eigen::Vector3d(dir.normalized() * shaft.radius)
                                                         : Eigen::Vector3d::Zero());
    draw_gap(img, p, sp, ras.best_point, kGapToEnvelope, "shaft to envelope section: " + mm_text(ras.best),
             48);
  }
  plot::draw_marker(img, p, p.to_pixel(pl.origin), kAxis, 3);
  plot::draw_scale_bar(img, p);
  plot::draw_frame(img, p);
  std::vector<plot::LegendEntry> entries{
      {"mesh section (triangle-plane segments)", kMeshSectionColor, plot::LegendEntry::line},
      {"envelope section (sigma <= 0; boundary darker)", kEnvelopeFill, plot::LegendEntry::box},
      {"endoscope shaft section (radius " + mm_text(shaft.radius) + ")", kShaftColor, plot::LegendEntry::box},
      {"tip", kAxis, plot::LegendEntry::box}};
  plot::draw_legend(img, left, top + S + 60, "", entries);
  auto z = [](double x) { return std::abs(x) < 5e-4 ? 0.0 : x; };  // no "-0.000"
  char axes[200];
  std::snprintf(axes, sizeof axes,
                "u = (%.3f, %.3f, %.3f), v = (%.3f, %.3f, %.3f) in the base frame; seen along the normal",
                z(pl.u_axis.x()), z(pl.u_axis.y()), z(pl.u_axis.z()), z(pl.v_axis.x()), z(pl.v_axis.y()),
                z(pl.v_axis.z()));
  plot::put_text(img, axes, left, top + S + 60 + 4 * 22 + 14, 0.42, Color{70, 70, 70});
  plot::draw_figure_title(img, opt.title, opt.subtitle);
  fig.panels.push_back(p);
  fig.image = plot::to_image(img);
  return fig;
}

}  // namespace fg

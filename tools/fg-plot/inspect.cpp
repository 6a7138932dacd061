// fg-plot section and targets (the inspection pictures), and the arm picture's chosen view.
#include <cmath>

#include "cli.hpp"
#include "envelope/core/mesh.hpp"
#include "formats/envelope_json.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"
#include "formats/trajectory_csv.hpp"
#include "franka_arm.hpp"
#include "pictures.hpp"
#include "plot/plot_arm.hpp"
#include "plot/plot_section.hpp"
#include "plot/plot_targets.hpp"

namespace fg::plot_tool {

namespace {

Eigen::Vector3d vec3(const std::vector<double>& v, const std::string& flag) {
  if (v.size() != 3)
    throw InputError(flag + ": expected 3 comma-separated numbers, got " + std::to_string(v.size()));
  const Eigen::Vector3d out(v[0], v[1], v[2]);
  if (!out.allFinite()) throw InputError(flag + ": not finite");
  return out;
}

void place_dwells(const Flags& f, std::vector<InspectionTarget>& targets, const Table& safe,
                  const std::string& name) {
  if (f.ref_path.empty())
    locate_dwells(targets, safe, name);
  else
    dwells_from_reference(targets, read_reference(f.ref_path), display_name(f.ref_path));
}

}  // namespace

void add_inspect_flags(CLI::App& app, Flags& f) {
  CLI::App* sec = f.section = app.add_subcommand(
      "section",
      "Cross-section through the tool tip: mesh, envelope and endoscope shaft, with the gaps in mm");
  sec->add_option("--mesh", f.mesh_path, "Blade mesh")->required();
  cli::add_placement_flags(*sec, f.place, "mesh");
  sec->add_option("--envelope", f.env_path, "Envelope JSON");
  sec->add_option("--safe", f.safe_path, "Safe trajectory CSV (t,x,y,z; with q1..q7 the tool axis from them)")
      ->required();
  sec->add_option("--t", f.at_t, "The plane through the tip at this time, s (the nearest row)")
      ->check(cli::in_range(-kMaxPlotTime, kMaxPlotTime));
  sec->add_option("--target", f.target_id, "... or at the middle of this target's dwell (needs --report)")
      ->check(cli::in_range(1, 1000000));
  sec->add_option("--report", f.report_path, "fg-filter's report (task.targets) for --target");
  sec->add_option("--reference", f.ref_path,
                  "The run's reference CSV: --target's dwell from its target column");
  sec->add_option("--normal", f.normal,
                  "Plane normal x,y,z (default: the tool axis from q, else the velocity)")
      ->expected(3)
      ->delimiter(',');
  sec->add_option("--half-width", f.half_width, "Half the side of the square shown around the tip, m")
      ->capture_default_str()
      ->check(cli::positive(10));
  sec->add_option("--tool-length", f.tool_length,
                  "Franka: endoscope length, flange to tip, m (as fg-filter's)")
      ->capture_default_str()
      ->check(cli::positive(10));
  sec->add_option("--tool-radius", f.tool_radius, "Franka: endoscope shaft radius, m (as fg-filter's)")
      ->capture_default_str()
      ->check(cli::positive(1));
  sec->add_option("--size", f.width, "Panel side in pixels (default 800)")->check(cli::in_range(200, 4096));
  sec->add_option("-o,--output", f.out, "Output PNG (default stdout)");
  sec->add_option("--title", f.title, "Picture title");
  CLI::App* tg = f.targets = app.add_subcommand(
      "targets",
      "Distance from the tip to each inspection target over time, dwells, tolerance, reached/missed");
  tg->add_option("--safe", f.safe_path, "Safe trajectory CSV (t,x,y,z,...,xr,yr,zr)")->required();
  tg->add_option("--report", f.report_path, "fg-filter's report of that run (task.targets)")->required();
  tg->add_option(
      "--reference", f.ref_path,
      "The run's reference CSV: the dwells from its target column (else: where xr,yr,zr stand at a target)");
  tg->add_flag("--linear", f.linear, "Linear distance axis (default: log)");
  tg->add_option("--width", f.width, "Picture width in pixels (default 1200)")
      ->check(cli::in_range(600, 8192));
  tg->add_option("--panel-height", f.height, "Height of each target's panel in pixels (default 260)")
      ->check(cli::in_range(120, 4096));
  tg->add_option("-o,--output", f.out, "Output PNG (default stdout)");
  tg->add_option("--title", f.title, "Picture title");
}

void add_arm_view_flags(CLI::App* arm, Flags& f) {
  arm->add_option("--view", f.view,
                  "Oblique view as azimuth,elevation in degrees (as --azimuth, --elevation)")
      ->expected(2)
      ->delimiter(',');
  arm->add_option(
         "--eye", f.eye,
         "Oblique view from this point x,y,z, m (with --look-at; orthographic: the direction counts)")
      ->expected(3)
      ->delimiter(',');
  arm->add_option("--look-at", f.look_at, "... towards this point x,y,z, m")->expected(3)->delimiter(',');
  arm->add_option("--mesh", f.mesh_path, "Blade mesh drawn in every panel (opaque, grey)");
  cli::add_placement_flags(*arm, f.place, "mesh");
}

void arm_view(const Flags& f, double& azimuth, double& elevation) {
  const bool view = !f.view.empty(), eye = !f.eye.empty() || !f.look_at.empty();
  if (view && eye) throw InputError("--view: give either --view or --eye/--look-at, not both");
  if (view && (f.arm->count("--azimuth") || f.arm->count("--elevation")))
    throw InputError("--view: give either --view or --azimuth/--elevation, not both");
  if (view) {
    if (f.view.size() != 2 || !std::isfinite(f.view[0]) || !std::isfinite(f.view[1]) ||
        std::abs(f.view[0]) > 360 || std::abs(f.view[1]) > 90)
      throw InputError("--view: expected azimuth,elevation in degrees (|azimuth| <= 360, |elevation| <= 90)");
    azimuth = f.view[0];
    elevation = f.view[1];
  } else if (eye) {
    if (f.eye.empty() || f.look_at.empty()) throw InputError("--eye: --eye and --look-at come together");
    const Eigen::Vector3d e = vec3(f.eye, "--eye"), l = vec3(f.look_at, "--look-at");
    if ((e - l).norm() <= 1e-12) throw InputError("--eye: the same point as --look-at (no direction)");
    view_from_eye(e, l, azimuth, elevation);
  }
}

Picture section_picture(const Flags& f) {
  const bool by_t = f.section->count("--t") > 0, by_target = f.section->count("--target") > 0;
  if (by_t == by_target) throw InputError("--t: give either --t or --target (with --report)");
  if (by_target && f.report_path.empty())
    throw InputError("--target: needs --report (fg-filter's report of the run)");
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  if (!f.normal.empty()) {
    normal = vec3(f.normal, "--normal");
    if (!(normal.norm() > 1e-12)) throw InputError("--normal: must not be zero");
  }
  Picture p;
  const TriangleMesh mesh = load_mesh(f.mesh_path, mesh_load_options_of(f));
  check_plot_range(mesh.vertices, display_name(f.mesh_path) + ": vertex");
  const std::vector<SuperEllipsoid> ses = checked_envelope_of(f.env_path);
  const Table safe = read_csv(f.safe_path, {"t", "x", "y", "z"});
  const std::string name = display_name(f.safe_path);
  double t = f.at_t;
  std::string when;
  if (by_target) {
    std::vector<InspectionTarget> targets = read_inspection_targets(f.report_path);
    place_dwells(f, targets, safe, name);
    const InspectionTarget& tg = target_by_id(targets, f.target_id, display_name(f.report_path));
    t = 0.5 * (tg.dwell_begin + tg.dwell_end);
    when = "the middle of target " + std::to_string(tg.id) + "'s dwell, ";
  }
  const SectionPose pose = section_pose(safe, t, franka_kinematics(f.tool_length, f.tool_radius), name,
                                        f.tool_length, f.tool_radius, normal);
  const SectionPlane plane = section_plane(pose.tip, f.normal.empty() ? pose.axis : normal);
  PlotSectionOptions opt;
  opt.half_width = f.half_width;
  if (f.width) opt.size = f.width;
  if (!f.title.empty()) opt.title = f.title;
  opt.subtitle = when + "t = " + format_double(pose.t) + " s (row " + std::to_string(pose.row + 1) +
                 "); plane normal " +
                 (f.normal.empty() ? (pose.from_q ? "the tool axis (from q)" : "the velocity (no q columns)")
                                   : std::string("--normal"));
  const SectionFigure fig = plot_section(mesh, ses, plane, pose.shaft, opt);
  cli::info("section at t = " + cli::qty(pose.t, "s") + ": shaft to mesh " + cli::qty(fig.shaft_to_mesh, "m") +
            ", shaft to envelope " +
            (std::isfinite(fig.shaft_to_envelope) ? cli::qty(fig.shaft_to_envelope, "m") : std::string("none in view")));
  p.image = fig.image;
  p.inputs = {f.mesh_path, f.env_path, f.safe_path, f.report_path, f.ref_path};
  return p;
}

Picture targets_picture(const Flags& f) {
  Picture p;
  const Table safe = read_csv(f.safe_path, {"t", "x", "y", "z"});
  const std::string name = display_name(f.safe_path);
  std::vector<InspectionTarget> targets = read_inspection_targets(f.report_path);
  place_dwells(f, targets, safe, name);
  const std::vector<Eigen::Vector3d> tip = tip_path(safe, name);
  if (tip.size() < 2) throw InputError(name + ": need at least 2 rows");
  const std::vector<double> t = safe.get("t");
  if (!(std::abs(t.front()) <= kMaxPlotTime && std::abs(t.back()) <= kMaxPlotTime))
    throw InputError(name + ": t outside the plotting range (|t| <= " + format_double(kMaxPlotTime) + " s)");
  PlotTargetsOptions opt;
  opt.log_distance = !f.linear;
  if (f.width) opt.width = f.width;
  if (f.height) opt.panel_height = f.height;
  if (!f.title.empty()) opt.title = f.title;
  for (const InspectionTarget& tg : targets)
    cli::info("target " + std::to_string(tg.id) + ": " + (tg.reached ? "reached" : "missed (" + tg.reason + ")") +
              ", first within " + cli::qty(tg.tolerance, "m") + " at t = " + cli::qty(tg.first_within_t, "s") +
              ", dwell " + cli::num(tg.dwell_begin) + " .. " + cli::qty(tg.dwell_end, "s"));
  p.image = plot_targets(t, tip, targets, opt).image;
  p.inputs = {f.safe_path, f.report_path, f.ref_path};
  return p;
}

}  // namespace fg::plot_tool

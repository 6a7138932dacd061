// fg-filter: safe trajectory of a robot tracking a reference under FG-HOCBF / HOCBF / APF.
//   fg-filter --envelope env.json --method fg-hocbf|hocbf|apf [--robot franka|point]
//             [ref.csv|-] [-o safe.csv] [--report report.json] [--timing timing.json]
// The report is deterministic (byte-identical reruns); wall-clock figures go to --timing only.
// Output columns (CONTRACT.md): t,x,y,z,vx,vy,vz,xr,yr,zr,h_min[,q1..q7,dq1..dq7,tau1..tau7].
// Exit 1 when the safe trajectory enters the envelope (sigma below minus its rounding tolerance,
// barrier.hpp sigma_tolerance, at or between samples), a body part enters its grown envelope,
// a joint limit breaks (finite differences of the written columns), the Franka's QP was
// infeasible at a step, or (--require-task) the goal is not reached; unless --allow-unsafe
// (warning, exit 0). Bad input: exit 2.
#include <memory>
#include <sstream>

#include "cli.hpp"
#include "geometry/superellipsoid.hpp"
#include "formats/envelope_json.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"
#include "formats/trajectory_csv.hpp"
#include "safety/filter.hpp"
#include "safety/joint_trajectory.hpp"
#include "safety/metrics.hpp"
#include "safety/point_robot.hpp"
#include "safety/franka_robot.hpp"

int main(int argc, char** argv) {
  CLI::App app{"fg-filter: simulate a robot tracking a reference under FG-HOCBF, HOCBF or APF", "fg-filter"};
  fg::cli::Common common;
  fg::cli::add_common(app, common);
  std::string envelope_path, input = "-", output = "-", report_path, timing_path, guide_sign = "score",
                             guide_end = "cleared", method = "fg-hocbf", robot_name = "franka",
                             barrier = "radial", body_barrier = "radial";
  bool allow_unsafe = false;
  double mass = 1.0;
  fg::FilterOptions opt;
  app.add_option("reference", input, "Reference CSV (t,x,y,z[,vx,vy,vz]); '-' or none: stdin");
  app.add_option("--envelope", envelope_path, "Envelope JSON")->required();
  app.add_option("--method", method, "fg-hocbf | hocbf | apf")->capture_default_str();
  app.add_option("--robot", robot_name, "franka | point")->capture_default_str();
  app.add_option("-o,--output", output, "Safe trajectory CSV ('-': stdout)");
  app.add_option("--report", report_path, "JSON report (metrics, QP statistics, guidance events)");
  std::string joint_path;
  app.add_option("--joint-trajectory", joint_path,
                 "Franka at 1 kHz: write t,q1..q7,dq1..dq7 for a libfranka motion generator (docs/replay.md)");
  app.add_option("--timing", timing_path,
                 "JSON wall-clock figures (qp_median_us, qp_max_us, step_median_us, ...)");
  app.add_flag("--allow-unsafe", allow_unsafe, "Exit 0 (with a warning) even if the trajectory is unsafe");
  app.add_option("--rate", opt.rate, "Control rate, Hz")->capture_default_str()
      ->check(fg::cli::positive(1e5));
  app.add_option("--mass", mass, "Point robot mass, kg")->capture_default_str()
      ->check(fg::cli::positive(1e4));
  app.add_option("--stiffness", opt.nominal.stiffness, "PD stiffness K of eq. 20, N/m")
      ->capture_default_str()
      ->check(fg::cli::in_range(0, 1e6));
  app.add_option("--damping", opt.nominal.damping, "PD damping D of eq. 20, N s/m")->capture_default_str()
      ->check(fg::cli::in_range(0, 1e5));
  app.add_option("--barrier", barrier, "Barrier form of the tip rows: sigma | radial")->capture_default_str();
  app.add_option("--body-barrier", body_barrier, "Franka: barrier form of the whole-body rows: sigma | radial")
      ->capture_default_str();
  app.add_option("--alpha1", opt.barrier.alpha1, "HOCBF gain alpha1 of eq. 21, 1/s")->capture_default_str()
      ->check(fg::cli::positive(1e4));
  app.add_option("--alpha2", opt.barrier.alpha2, "HOCBF gain alpha2 of eq. 21, 1/s")->capture_default_str()
      ->check(fg::cli::positive(1e4));
  app.add_option("--clearance", opt.clearance,
                 "Clearance kept between the tip and the envelope, m (< 0: the tool radius on the Franka, 0 on the "
                 "point robot)")
      ->capture_default_str();
  double tool_length = opt.whole_body.tool_length;
  app.add_option("--tool-length", tool_length, "Franka: endoscope length, flange to tip along flange z, m")
      ->capture_default_str();
  app.add_option("--tool-radius", opt.whole_body.tool_radius, "Franka: endoscope shaft radius, m")
      ->capture_default_str();
  app.add_option("--cull-distance", opt.whole_body.cull_distance,
                 "Franka: whole-body pairs farther than this from a barrier set's bounding sphere get no row, m")
      ->capture_default_str();
  bool no_whole_body = false, no_joint_limits = false;
  app.add_flag("--no-whole-body", no_whole_body, "Franka: tip rows only (no tool shaft or link rows)");
  app.add_flag("--no-joint-limits", no_joint_limits, "Franka: no joint-limit rows in the QP (the verdict still checks)");
  bool require_task = false, allow_unfinished = false;
  app.add_flag("--require-task", require_task, "Exit 1 when the task is not done (the default; kept for old scripts)");
  app.add_flag("--allow-unfinished", allow_unfinished,
               "An unfinished task (goal not reached) is a warning and exit 0 instead of exit 1");
  app.add_option("--goal-tolerance", opt.goal_tolerance,
                 "Task done when the last tip position is within this of the last reference point, m")
      ->capture_default_str();
  app.add_option("--guide-slew", opt.guide_slew,
                 "Franka: the guiding force ramps on and off at this rate, N/s (0: steps as eqs. 18-19 give it)")
      ->capture_default_str()
      ->check(fg::cli::in_range(0, 1e6));
  double ramp_time = 0.5;
  app.add_option("--gain-ramp", ramp_time,
                 "Franka: orientation/posture gains ramped on over this time, s (the first torque is g(q0))")
      ->capture_default_str()
      ->check(fg::cli::in_range(0, 100));
  app.add_option("--force-limit", opt.force_limit, "Per-axis force limit, N")->capture_default_str()
      ->check(fg::cli::positive(1e6));
  app.add_option("--speed-limit", opt.speed_limit, "Tip speed limit kept by a CBF row, m/s (0: off)")
      ->capture_default_str()
      ->check(fg::cli::in_range(0, 10));
  app.add_option("--margin-gain", opt.margin_gain, "Sampled-data margin gain")->capture_default_str()
      ->check(fg::cli::in_range(0, 1e6));
  app.add_option("--margin-floor", opt.margin_floor, "Constant sampled-data margin (units of psi2)")
      ->capture_default_str()
      ->check(fg::cli::in_range(0, 1e6));
  std::string guidance_mode = "plan";
  app.add_option("--guidance", guidance_mode,
                 "fg-hocbf's guiding force: plan (the detour planned from the whole reference, "
                 "guidance_plan.hpp) | paper (eqs. 15-19 as the paper gives them, guidance.hpp)")
      ->capture_default_str();
  app.add_option("--plan-margin", opt.plan.margin, "Guidance plan: margin kept beyond the grown envelope, m")
      ->capture_default_str()
      ->check(fg::cli::in_range(0, 1));
  app.add_option("--plan-lateral-accel", opt.plan.lateral_accel,
                 "Guidance plan: peak acceleration of the planned detour's transitions, m/s^2")
      ->capture_default_str()
      ->check(fg::cli::positive(100));
  app.add_option("--plan-lead", opt.plan.lead, "Guidance plan: the detour is complete this long before a conflict, s")
      ->capture_default_str()
      ->check(fg::cli::in_range(0, 10));
  app.add_option("--plan-max-offset", opt.plan.max_offset, "Guidance plan: largest detour searched, m")
      ->capture_default_str()
      ->check(fg::cli::positive(2));
  app.add_option("--beta", opt.guidance.beta, "Eq. 18 weight beta")->capture_default_str()
      ->check(fg::cli::in_range(0, 1));
  app.add_option("--guide-force", opt.guidance.eta_a, "Eq. 19 bound of F_a, N")->capture_default_str()
      ->check(fg::cli::in_range(0, 1e4));
  app.add_option("--guide-force-b", opt.guidance.eta_b, "Eq. 19 bound of F_b, N")->capture_default_str()
      ->check(fg::cli::in_range(0, 1e4));
  app.add_option("--guide-rate", opt.guidance.tau, "Eq. 19 growth rate tau, 1/s")->capture_default_str()
      ->check(fg::cli::positive(1e4));
  app.add_option("--guide-sign", guide_sign,
                 "Sign of the eq. 18 axis: surface-rim | element | velocity | score (guidance.hpp)")
      ->capture_default_str();
  app.add_option("--guide-end", guide_end,
                 "End of F_a: passed | cleared | beside-rim | entered-left (guidance.hpp)")
      ->capture_default_str();
  app.add_flag("--guide-hold-pd", opt.guidance.hold_pd,
               "Beyond the paper: drop the PD stiffness part opposing F_a while it acts (guidance.hpp)");
  app.add_option("--guide-rim-stiffness", opt.guidance.rim_stiffness,
                 "Beyond the paper: F_a bound = min(--guide-force, this x (rim distance + "
                 "--guide-rim-margin)), N/m (0: off)")
      ->capture_default_str()
      ->check(fg::cli::in_range(0, 1e7));
  app.add_option("--guide-rim-margin", opt.guidance.rim_margin, "See --guide-rim-stiffness, m")
      ->capture_default_str()
      ->check(fg::cli::in_range(0, 1));
  app.add_option("--apf-gain", opt.apf.gain, "APF repulsion gain k, N m^2")->capture_default_str()
      ->check(fg::cli::in_range(0, 1e3));
  app.add_option("--apf-range", opt.apf.rho0, "APF influence range rho0, m")->capture_default_str()
      ->check(fg::cli::positive(10));
  return fg::cli::run(app, argc, argv, [&] {
    opt.method = fg::parse_filter_method(method);
    opt.guidance_mode = fg::parse_guidance_mode(guidance_mode);
    if (require_task && allow_unfinished)
      throw std::invalid_argument("--require-task and --allow-unfinished contradict each other");
    if (barrier != "sigma" && barrier != "radial")
      throw std::invalid_argument("--barrier: expected sigma or radial, got '" + barrier + "'");
    opt.barrier.form = barrier == "sigma" ? fg::BarrierForm::sigma : fg::BarrierForm::radial;
    if (body_barrier != "sigma" && body_barrier != "radial")
      throw std::invalid_argument("--body-barrier: expected sigma or radial, got '" + body_barrier + "'");
    opt.whole_body.form = body_barrier == "sigma" ? fg::BarrierForm::sigma : fg::BarrierForm::radial;
    if (guide_sign == "surface-rim")
      opt.guidance.sign = fg::GuidanceSign::surface_rim;
    else if (guide_sign == "element")
      opt.guidance.sign = fg::GuidanceSign::element;
    else if (guide_sign == "velocity")
      opt.guidance.sign = fg::GuidanceSign::velocity;
    else if (guide_sign == "score")
      opt.guidance.sign = fg::GuidanceSign::score;
    else
      throw std::invalid_argument("--guide-sign: expected surface-rim, element, velocity or score, got '" +
                                  guide_sign + "'");
    if (guide_end == "beside-rim")
      opt.guidance.end = fg::GuidanceEnd::beside_rim;
    else if (guide_end == "entered-left")
      opt.guidance.end = fg::GuidanceEnd::entered_left;
    else if (guide_end == "passed")
      opt.guidance.end = fg::GuidanceEnd::passed;
    else if (guide_end == "cleared")
      opt.guidance.end = fg::GuidanceEnd::cleared;
    else
      throw std::invalid_argument("--guide-end: expected beside-rim, entered-left, passed or cleared, got '" +
                                  guide_end + "'");
    if (!(tool_length > 0.0)) throw std::invalid_argument("--tool-length: must be > 0 m, got " + fg::format_double(tool_length));
    if (!(opt.whole_body.tool_radius > 0.0))
      throw std::invalid_argument("--tool-radius: must be > 0 m, got " + fg::format_double(opt.whole_body.tool_radius));
    if (!(opt.goal_tolerance > 0.0))
      throw std::invalid_argument("--goal-tolerance: must be > 0 m, got " + fg::format_double(opt.goal_tolerance));
    if (!joint_path.empty() && (robot_name != "franka" || opt.rate != 1000.0))
      throw std::invalid_argument("--joint-trajectory: needs --robot franka at --rate 1000 (libfranka's 1 kHz loop)");
    opt.whole_body.tool_length = tool_length;
    opt.whole_body.enabled = !no_whole_body;
    opt.joint_limits.enabled = !no_joint_limits;
    const std::vector<fg::SuperEllipsoid> ses = fg::superellipsoids_of(fg::read_envelope(envelope_path));
    const fg::Reference ref = fg::read_reference(input);
    std::unique_ptr<fg::Robot> robot;
    if (robot_name == "point") {
      robot = std::make_unique<fg::PointRobot>(fg::PointRobotOptions{mass});
    } else if (robot_name == "franka") {
      fg::FrankaRobotOptions ro;
      ro.model.tool_offset = Eigen::Vector3d(0.0, 0.0, tool_length);
      ro.gain_ramp_time = ramp_time;
      robot = std::make_unique<fg::FrankaRobot>(ro);
    } else {
      throw std::invalid_argument("--robot: expected point or franka, got '" + robot_name + "'");
    }
    fg::cli::Progress bar("filter", 1000);
    opt.progress = [&](double f) { bar.update(static_cast<std::uint64_t>(f * 1000)); };
    const fg::FilterResult res = fg::run_filter(ses, ref, fg::display_name(input), *robot, opt);
    bar.finish();
    const fg::Metrics m = fg::compute_metrics(res, opt.goal_tolerance);
    fg::OutputSet outputs({envelope_path, input});
    if (!joint_path.empty())
      outputs.add(joint_path, [&](std::ostream& os) { fg::write_csv(os, fg::joint_trajectory_table(res)); });
    outputs.add(output, [&](std::ostream& os) { fg::write_csv(os, fg::filter_table(res)); });
    if (!report_path.empty())
      outputs.add(report_path, [&](std::ostream& os) { os << fg::metrics_json(m, res, opt).dump(2) << "\n"; });
    if (!timing_path.empty())
      outputs.add(timing_path, [&](std::ostream& os) { os << fg::timing_json(res, opt.rate).dump(2) << "\n"; });
    outputs.commit();
    std::ostringstream msg;
    msg << fg::to_string(opt.method) << " on " << res.robot << ": detour "
        << fg::format_double(m.detour_length) << " m, min sigma " << fg::format_double(m.min_sigma_between)
        << ", infeasible steps " << res.infeasible_steps;
    fg::cli::info(msg.str());
    const std::string why = fg::verdict_message(m, res, !allow_unfinished);
    if (allow_unfinished && !m.task_done) fg::cli::warn(fg::task_message(m) + " (--allow-unfinished)");
    if (!why.empty()) {
      if (allow_unsafe)
        fg::cli::warn(why + " (--allow-unsafe)");
      else
        throw fg::CheckFailed(why);
    }
  });
}

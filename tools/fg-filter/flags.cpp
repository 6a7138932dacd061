#include "flags.hpp"

#include <utility>
#include <vector>

#include "choice.hpp"
#include "cli.hpp"
#include "formats/io.hpp"
#include "safety/franka_robot.hpp"
#include "safety/point_robot.hpp"

namespace fg::filter_tool {

namespace {

// Inputs, outputs, robot, barrier, QP rows and limits (in --help order).
void add_control_flags(CLI::App& app, Flags& f) {
  app.add_option("reference", f.input, "Reference CSV (t,x,y,z[,vx,vy,vz]); '-' or none: stdin");
  app.add_option("--envelope", f.envelope_path, "Envelope JSON")->required();
  app.add_option("--method", f.method, "fg-hocbf | hocbf | apf")->capture_default_str();
  app.add_option("--robot", f.robot_name, "franka | point")->capture_default_str();
  app.add_option("-o,--output", f.output, "Safe trajectory CSV ('-': stdout)");
  app.add_option("--report", f.report_path, "JSON report (metrics, QP statistics, guidance events)");
  app.add_option("--joint-trajectory", f.joint_path,
                 "Franka at --rate 1000: also write t,q1..q7,dq1..dq7 (rad, rad/s), one row per 1 ms, for a libfranka "
                 "motion generator");
  app.add_option("--timing", f.timing_path,
                 "Also write wall-clock figures as JSON (QP and step times, us; kept out of the report)");
  app.add_flag("--allow-unsafe", f.allow_unsafe, "Exit 0 (with a warning) even when a check fails");
  app.add_option("--rate", f.opt.rate, "Control rate, Hz (the Franka: 1000 only)")->capture_default_str()
      ->check(fg::cli::positive(1e5));
  app.add_option("--mass", f.mass, "Point robot: mass, kg")->capture_default_str()
      ->check(fg::cli::positive(1e4));
  app.add_option("--stiffness", f.opt.nominal.stiffness, "Nominal PD stiffness K (eq. 20), N/m")
      ->capture_default_str()
      ->check(fg::cli::in_range(0, 1e6));
  app.add_option("--damping", f.opt.nominal.damping, "Nominal PD damping D (eq. 20), N s/m")->capture_default_str()
      ->check(fg::cli::in_range(0, 1e5));
  app.add_option("--barrier", f.barrier, "Barrier of the tip rows: radial ((sigma + 1)^(1/2n) - 1) | sigma (eq. 15 as written)")->capture_default_str();
  app.add_option("--body-barrier", f.body_barrier, "Franka: barrier of the whole-body rows: radial | sigma")
      ->capture_default_str();
  app.add_option("--alpha1", f.opt.barrier.alpha1, "HOCBF class-K gain alpha1 (eq. 21), 1/s")->capture_default_str()
      ->check(fg::cli::positive(1e4));
  app.add_option("--alpha2", f.opt.barrier.alpha2, "HOCBF class-K gain alpha2 (eq. 21), 1/s")->capture_default_str()
      ->check(fg::cli::positive(1e4));
  app.add_option("--clearance", f.opt.clearance,
                 "Clearance kept between the tip and the envelope, m (< 0: the tool radius on the Franka, 0 on the "
                 "point robot)")
      ->capture_default_str();
  app.add_option("--q0", f.start_q,
                 "Franka: the start configuration q1,...,q7 (rad) instead of IK at the first row; its tip must be "
                 "within 1 mm of the first row")
      ->delimiter(',')
      ->expected(7);
  app.add_option("--tool-mass", f.tool_mass,
                 "Franka: the endoscope's mass at its centre (half-way along the tool), kg (0: the bare arm)")
      ->capture_default_str()
      ->check(fg::cli::in_range(0, 3));
  app.add_option("--tool-length", f.tool_length, "Franka: endoscope length, flange to tip along flange z, m")
      ->capture_default_str();
  app.add_option("--body-clearance", f.opt.whole_body.clearance,
                 "Franka: clearance kept between the surface of every guarded body (the endoscope shaft, the links) "
                 "and the envelope, m; the tip's automatic --clearance is the shaft radius plus this")
      ->capture_default_str()
      ->check(fg::cli::in_range(0, 1));
  app.add_option("--tool-radius", f.opt.whole_body.tool_radius, "Franka: endoscope shaft radius, m")
      ->capture_default_str();
  app.add_option("--cull-distance", f.opt.whole_body.cull_distance,
                 "Franka: a body and a super-ellipsoid farther apart than this get no QP row at that step, m")
      ->capture_default_str();
  app.add_flag("--no-whole-body", f.no_whole_body, "Franka: guard the tip only (no rows for the endoscope shaft or the links)");
  app.add_option("--body-sliding", f.body_sliding,
                 "Franka: on: the whole-body rows hold the minimum over each body's axis as its closest point "
                 "slides (psi2 less h_st^2 / h_ss); off: the closest point is held as a point fixed to its link")
      ->capture_default_str();
  app.add_option("--tracking", f.tracking,
                 "Franka: how the nominal torque carries eq. 20's force: paper (through the task-space controller, "
                 "as the paper's point mass; the tip lags a moving reference by mm) or decoupled (6-D "
                 "operational-space inverse dynamics with the reference's acceleration fed forward)")
      ->capture_default_str();
  app.add_flag("--no-joint-limits", f.no_joint_limits, "Franka: no joint-limit rows in the QP (the limits are still checked afterwards)");
  app.add_flag("--no-retime", f.no_retime,
               "Franka: one run with the reference's clock as given (no slowing or stop where the QP needed a "
               "relaxation or a limit broke)");
  app.add_option("--retime-runs", f.opt.retime.max_runs,
                 "Franka: at most this many filter runs: the reference as given, then with its clock slowed where a "
                 "run needed a relaxation or broke a limit, the last one braking the reference to a stop before it")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  app.add_flag("--allow-unfinished", f.allow_unfinished,
               "A target not reached is a warning and exit 0 instead of exit 1");
  app.add_option("--target-tolerance,--goal-tolerance", f.opt.goal_tolerance,
                 "A target is reached when the tip stays within this of it over its whole dwell (the reference's "
                 "target column; without it the last row), m")
      ->capture_default_str();
  app.add_option("--guide-slew", f.opt.guide_slew,
                 "Franka: the guiding force ramps on and off at most this fast, N/s (0: it steps)")
      ->capture_default_str()
      ->check(fg::cli::in_range(0, 1e6));
  app.add_option("--gain-ramp", f.ramp_time,
                 "Franka: orientation and posture gains ramp on over this time, s (the first torque holds gravity)")
      ->capture_default_str()
      ->check(fg::cli::in_range(0, 100));
  app.add_option("--force-limit", f.opt.force_limit, "Limit of the commanded tip force, per axis, N")->capture_default_str()
      ->check(fg::cli::positive(1e6));
  app.add_option("--speed-limit", f.opt.speed_limit, "Tip speed limit kept by a barrier row, m/s (0: off)")
      ->capture_default_str()
      ->check(fg::cli::in_range(0, 10));
  app.add_option("--margin-gain", f.opt.margin_gain, "Sampled-data margin: gain on the change of each row over the last period (0: no margin)")->capture_default_str()
      ->check(fg::cli::in_range(0, 1e6));
  app.add_option("--margin-floor", f.opt.margin_floor, "Sampled-data margin: constant added to every barrier row, h/s^2 (at rest h stays >= this / (alpha1 "
                 "alpha2))")
      ->capture_default_str()
      ->check(fg::cli::in_range(0, 1e6));
}

// The guiding force (eqs. 15-19 and the planned detour) and the APF baseline.
void add_guidance_flags(CLI::App& app, Flags& f) {
  app.add_option("--guidance", f.guidance_mode,
                 "fg-hocbf's guiding force: plan (a detour planned from the whole reference beforehand) | paper "
                 "(eqs. 15-19: pushed aside when the reference meets a judgment set)")
      ->capture_default_str();
  app.add_option("--plan-margin", f.opt.plan.margin, "--guidance plan: margin kept beyond the grown envelope, m")
      ->capture_default_str()
      ->check(fg::cli::in_range(0, 1));
  app.add_option("--plan-lateral-accel", f.opt.plan.lateral_accel,
                 "--guidance plan: peak lateral acceleration of the detour's transitions, m/s^2")
      ->capture_default_str()
      ->check(fg::cli::positive(100));
  app.add_option("--plan-lead", f.opt.plan.lead, "--guidance plan: the detour is complete this long before a conflict, s")
      ->capture_default_str()
      ->check(fg::cli::in_range(0, 10));
  app.add_option("--plan-max-offset", f.opt.plan.max_offset, "--guidance plan: largest detour offset searched, m")
      ->capture_default_str()
      ->check(fg::cli::positive(2));
  app.add_option("--beta", f.opt.guidance.beta, "--guidance paper: eq. 18 weight beta between position and velocity, in [0, 1]")->capture_default_str()
      ->check(fg::cli::in_range(0, 1));
  app.add_option("--guide-force", f.opt.guidance.eta_a, "--guidance paper: bound eta_a of the sideways force F_a (eq. 19), N")->capture_default_str()
      ->check(fg::cli::in_range(0, 1e4));
  app.add_option("--guide-force-b", f.opt.guidance.eta_b, "--guidance paper: bound eta_b of the forward force F_b (eq. 19), N")->capture_default_str()
      ->check(fg::cli::in_range(0, 1e4));
  app.add_option("--guide-rate", f.opt.guidance.tau, "--guidance paper: growth rate tau of both forces (eq. 19), 1/s")->capture_default_str()
      ->check(fg::cli::positive(1e4));
  app.add_option("--guide-sign", f.guide_sign,
                 "--guidance paper: side of the eq. 18 axis: score (signed eq. 18 score) | surface-rim (nearer rim) | element "
                 "(away from the centre) | velocity (along the reference velocity)")
      ->capture_default_str();
  app.add_option("--guide-end", f.guide_end,
                 "--guidance paper: F_a ends when the tip has: cleared (passed the whole surface) | passed (its mid-plane) | "
                 "beside-rim (reached its rim) | entered-left (left the judgment set)")
      ->capture_default_str();
  app.add_flag("--guide-hold-pd", f.opt.guidance.hold_pd,
               "--guidance paper: drop the PD stiffness part opposing F_a while it acts");
  app.add_option("--guide-rim-stiffness", f.opt.guidance.rim_stiffness,
                 "--guidance paper: bound F_a by this x (distance to the rim + --guide-rim-margin), N/m (0: off)")
      ->capture_default_str()
      ->check(fg::cli::in_range(0, 1e7));
  app.add_option("--guide-rim-margin", f.opt.guidance.rim_margin, "--guidance paper: see --guide-rim-stiffness, m")
      ->capture_default_str()
      ->check(fg::cli::in_range(0, 1));
  app.add_option("--apf-gain", f.opt.apf.gain, "--method apf: repulsion gain k, N m^2")->capture_default_str()
      ->check(fg::cli::in_range(0, 1e3));
  app.add_option("--apf-range", f.opt.apf.rho0, "--method apf: influence range rho0, m")->capture_default_str()
      ->check(fg::cli::positive(10));
}

// The expert tuning: listed by --help-all only, in these groups.
void hide_expert_flags(CLI::App& app) {
  const std::pair<const char*, std::vector<const char*>> groups[] = {
      {"Expert: controller and barriers",
       {"--stiffness", "--damping", "--barrier", "--body-barrier", "--alpha1", "--alpha2", "--cull-distance",
        "--guide-slew", "--gain-ramp", "--margin-gain", "--margin-floor", "--body-sliding", "--tracking"}},
      {"Expert: planned guidance (--guidance plan)",
       {"--plan-margin", "--plan-lateral-accel", "--plan-lead", "--plan-max-offset"}},
      {"Expert: the paper's guidance (--guidance paper)",
       {"--beta", "--guide-force", "--guide-force-b", "--guide-rate", "--guide-sign", "--guide-end", "--guide-hold-pd",
        "--guide-rim-stiffness", "--guide-rim-margin"}},
      {"Expert: APF (--method apf)", {"--apf-gain", "--apf-range"}},
      {"Expert: re-timing", {"--no-retime", "--retime-runs"}},
  };
  for (const auto& [group, names] : groups)
    for (const char* name : names) cli::expert(app.get_option(name), group);
}

}  // namespace

void add_flags(CLI::App& app, Flags& f) {
  add_control_flags(app, f);
  add_guidance_flags(app, f);
  // Values no run can use (NaN, infinities, beyond a bound): refused when parsed, exit 2.
  app.get_option("--clearance")->check(fg::cli::in_range(-1e3, 1.0));
  app.get_option("--tool-length")->check(fg::cli::in_range(0.0, 10.0));
  app.get_option("--tool-radius")->check(fg::cli::positive(1.0));
  app.get_option("--cull-distance")->check(fg::cli::in_range(0.0, 1e3));
  app.get_option("--target-tolerance")->check(fg::cli::positive(1e3));
  hide_expert_flags(app);
}

namespace {
void require_positive(double v, const std::string& flag) {
  if (!(v > 0.0)) throw std::invalid_argument(flag + ": must be > 0 m, got " + format_double(v));
}
}  // namespace

void check_flags(Flags& f) {
  FilterOptions& opt = f.opt;
  opt.method = parse_filter_method(f.method);
  opt.guidance_mode = parse_guidance_mode(f.guidance_mode);
  const cli::Choices<BarrierForm> forms = {{"sigma", BarrierForm::sigma}, {"radial", BarrierForm::radial}};
  opt.barrier.form = cli::parse_choice("--barrier", f.barrier, forms);
  opt.whole_body.form = cli::parse_choice("--body-barrier", f.body_barrier, forms);
  opt.guidance.sign = cli::parse_choice<GuidanceSign>("--guide-sign", f.guide_sign,
                                                      {{"surface-rim", GuidanceSign::surface_rim},
                                                       {"element", GuidanceSign::element},
                                                       {"velocity", GuidanceSign::velocity},
                                                       {"score", GuidanceSign::score}});
  opt.guidance.end = cli::parse_choice<GuidanceEnd>("--guide-end", f.guide_end,
                                                    {{"beside-rim", GuidanceEnd::beside_rim},
                                                     {"entered-left", GuidanceEnd::entered_left},
                                                     {"passed", GuidanceEnd::passed},
                                                     {"cleared", GuidanceEnd::cleared}});
  require_positive(f.tool_length, "--tool-length");
  require_positive(opt.whole_body.tool_radius, "--tool-radius");
  require_positive(opt.goal_tolerance, "--target-tolerance");
  if (!f.joint_path.empty() && (f.robot_name != "franka" || opt.rate != 1000.0))
    throw std::invalid_argument("--joint-trajectory: needs --robot franka at --rate 1000 (libfranka's 1 kHz loop)");
  // The Franka's model, gains and joint limits are those of libfranka's 1 kHz loop: another rate
  // ended in a task verdict or a QP failure (exit 1); the point robot takes any rate.
  if (f.robot_name == "franka" && opt.rate != 1000.0)
    throw std::invalid_argument("--rate: the Franka runs at 1000 Hz only (libfranka's 1 kHz control loop), got " +
                                format_double(opt.rate) + "; other rates need --robot point");
  opt.whole_body.tool_length = f.tool_length;
  if (!f.start_q.empty()) {
    if (f.robot_name != "franka") throw std::invalid_argument("--q0: needs --robot franka");
    if (f.start_q.size() != 7)
      throw std::invalid_argument("--q0: expected 7 joint angles, got " + std::to_string(f.start_q.size()));
    opt.start_q.resize(7);
    for (int i = 0; i < 7; ++i) {
      if (!std::isfinite(f.start_q[static_cast<std::size_t>(i)]))
        throw std::invalid_argument("--q0: q" + std::to_string(i + 1) + " is not finite");
      opt.start_q[i] = f.start_q[static_cast<std::size_t>(i)];
    }
  }
  opt.whole_body.enabled = !f.no_whole_body;
  opt.whole_body.sliding_correction =
      cli::parse_choice<bool>("--body-sliding", f.body_sliding, {{"on", true}, {"off", false}});
  opt.tracking = cli::parse_choice<Tracking>("--tracking", f.tracking,
                                            {{"paper", Tracking::paper}, {"decoupled", Tracking::decoupled}});
  opt.joint_limits.enabled = !f.no_joint_limits;
  opt.retime.enabled = !f.no_retime;
}

std::unique_ptr<Robot> make_robot(const Flags& f) {
  enum class Kind { point, franka };
  if (cli::parse_choice<Kind>("--robot", f.robot_name, {{"point", Kind::point}, {"franka", Kind::franka}}) ==
      Kind::point)
    return std::make_unique<PointRobot>(PointRobotOptions{f.mass});
  FrankaRobotOptions ro;
  ro.model.tool_offset = Eigen::Vector3d(0.0, 0.0, f.tool_length);
  ro.model.tool_mass = f.tool_mass;
  ro.gain_ramp_time = f.ramp_time;
  return std::make_unique<FrankaRobot>(ro);
}

}  // namespace fg::filter_tool

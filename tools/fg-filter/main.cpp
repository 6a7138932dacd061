// fg-filter: safe trajectory of a robot tracking a reference under FG-HOCBF / HOCBF / APF.
//   fg-filter --envelope env.json --method fg-hocbf|hocbf|apf [--robot franka|point]
//             [ref.csv|-] [-o safe.csv] [--report report.json] [--timing timing.json]
// The report is deterministic (byte-identical reruns); wall-clock figures go to --timing only.
// Output columns (formats/README.md): t,x,y,z,vx,vy,vz,xr,yr,zr,h_min[,q1..q7,dq1..dq7,tau1..tau7].
// Exit 1 when the safe trajectory enters the envelope (sigma below minus its rounding tolerance,
// barrier.hpp sigma_tolerance, at or between samples), a body part enters its grown envelope,
// a joint limit breaks (finite differences of the written columns), the Franka's QP was
// infeasible at a step (a row relaxed), the run stopped early (the reference re-timed to rest:
// retime.hpp), or a target is not reached (unless --allow-unfinished); unless --allow-unsafe
// (warning, exit 0). Bad input: exit 2.
#include <memory>
#include <sstream>

#include "cli.hpp"
#include "flags.hpp"
#include "geometry/superellipsoid.hpp"
#include "formats/envelope_json.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"
#include "formats/trajectory_csv.hpp"
#include "safety/filter.hpp"
#include "safety/joint_trajectory.hpp"
#include "safety/metrics.hpp"
#include "safety/retime.hpp"

int main(int argc, char** argv) {
  CLI::App app{"fg-filter: simulate a robot tracking a reference under FG-HOCBF, HOCBF or APF", "fg-filter"};
  fg::cli::Common common;
  fg::cli::add_common(app, common);
  fg::filter_tool::Flags f;
  fg::filter_tool::add_flags(app, f);
  fg::FilterOptions& opt = f.opt;
  return fg::cli::run(app, argc, argv, [&] {
    fg::filter_tool::check_flags(f);
    const std::vector<fg::SuperEllipsoid> ses = fg::superellipsoids_of(fg::read_envelope(f.envelope_path));
    if (const std::string caution = fg::near_box_caution(ses, opt); !caution.empty()) fg::cli::warn(caution);
    const fg::Reference ref = fg::read_reference(f.input);
    const std::unique_ptr<fg::Robot> robot = fg::filter_tool::make_robot(f);
    fg::cli::Progress bar("filter", 1000);
    opt.progress = [&](double x) { bar.update(static_cast<std::uint64_t>(x * 1000)); };
    const fg::FilterResult res = fg::run_filter_retimed(ses, ref, fg::display_name(f.input), *robot, opt);
    bar.finish();
    const fg::Metrics m = fg::compute_metrics(res, opt.goal_tolerance);
    fg::OutputSet outputs({f.envelope_path, f.input});
    if (!f.joint_path.empty())
      outputs.add(f.joint_path, [&](std::ostream& os) { fg::write_csv(os, fg::joint_trajectory_table(res)); });
    outputs.add(f.output, [&](std::ostream& os) { fg::write_csv(os, fg::filter_table(res)); });
    if (!f.report_path.empty())
      outputs.add(f.report_path, [&](std::ostream& os) { os << fg::metrics_json(m, res, opt).dump(2) << "\n"; });
    if (!f.timing_path.empty())
      outputs.add(f.timing_path, [&](std::ostream& os) { os << fg::timing_json(res, opt.rate).dump(2) << "\n"; });
    outputs.commit();
    std::ostringstream msg;
    msg << fg::to_string(opt.method) << " on " << res.robot << ": detour " << fg::cli::qty(m.detour_length, "m") << ", " << fg::clearance_summary(m, res) << ", infeasible steps "
        << res.infeasible_steps;
    fg::cli::info(msg.str());
    for (const std::string& note : res.plan_notes) fg::cli::warn(note);
    const std::string why = fg::verdict_message(m, res, !f.allow_unfinished);
    if (f.allow_unfinished && !m.task_done) fg::cli::warn(fg::task_message(m) + " (--allow-unfinished)");
    if (!why.empty()) {
      if (f.allow_unsafe)
        fg::cli::warn(why + " (--allow-unsafe)");
      else
        throw fg::CheckFailed(why);
    }
  });
}

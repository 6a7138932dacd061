// fg-plot targets: the distance from the tool tip to each inspection target over time, from a
// safe trajectory and fg-filter's report (task.targets, task.goal_tolerance).
//   One panel per target, stacked, sharing the time axis: the distance |p(t) - target| (mm, log
//   axis by default), the target's dwell shaded, the tolerance as a dashed line, a disc where the
//   tip was first within the tolerance, and the outcome (reached, or missed with the report's
//   reason) in the panel's legend line.
#pragma once
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "formats/trajectory_csv.hpp"
#include "plot/plot_image.hpp"

namespace fg {

// One entry of the report's task.targets, with its dwell placed on the trajectory's clock.
struct InspectionTarget {
  int id = 1;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, base frame
  double tolerance = 0.0;                              // m: task.goal_tolerance
  bool reached = false;
  std::string reason;                 // the report's reason when missed ("" when reached)
  double first_within_t = -1;         // s: first sample within the tolerance (-1: never)
  double dwell = 0;                   // s: the dwell's length in the report
  double dwell_held = 0;              // s: the time of it within the tolerance (report's dwell_held)
  double closest = 0, closest_t = 0;  // m, s: the report's closest_distance, closest_t
  double dwell_begin = std::numeric_limits<double>::quiet_NaN();  // s: locate_dwells
  double dwell_end = std::numeric_limits<double>::quiet_NaN();
  bool dwell_exact = false;  // true: the target's own rows (a reference with its target column);
                             // false: the whole time the reference stands at the target, which
                             // holds the dwell (a reference may settle there first)
  int retime_runs = 1;       // the report's retime.runs (1 when absent)
};

// task.targets and task.goal_tolerance of an fg-filter report (JSON). Throws InputError
// "<file>: ..." for unreadable JSON, a missing or empty task.targets, or a malformed entry.
std::vector<InspectionTarget> read_inspection_targets(const std::string& report_path);

// Places each target's dwell on the safe trajectory's clock: the run of consecutive rows whose
// reference (xr,yr,zr) stands at the target's position (within 1e-9 m), the run closest in length
// to the report's dwell. Throws InputError "<file>: ..." without xr,yr,zr or when the reference
// never stands there (a report of another run).
void locate_dwells(std::vector<InspectionTarget>& targets, const Table& safe, const std::string& file);

// The target with this id; InputError "<report>: no target K (its targets: 1, 2)" otherwise.
// The dwells from the reference's target column (its rows of target k, t from the first row):
// exact when the run was not re-timed (retime_runs 1). Throws InputError "<file>: ..." for a
// reference without a target column, a target it does not have, or a re-timed run (its clock
// is not the reference's).
void dwells_from_reference(std::vector<InspectionTarget>& targets, const Reference& ref,
                           const std::string& file);

const InspectionTarget& target_by_id(const std::vector<InspectionTarget>& targets, int id,
                                     const std::string& report);

struct PlotTargetsOptions {
  int width = 1200, panel_height = 260;  // pixels; at least 600 and 120
  bool log_distance = true;              // false: linear mm axis from 0
  std::string title = "Distance from the tool tip to each inspection target";
};

// t: s, strictly increasing; tip: m, same length (>= 2); targets: >= 1, dwells located. Panels
// "target<id>": u = t (s), v = distance in mm (log_v when log_distance). Throws
// std::invalid_argument on bad shapes or options.
Figure plot_targets(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& tip,
                    const std::vector<InspectionTarget>& targets, const PlotTargetsOptions& opt = {});

}  // namespace fg

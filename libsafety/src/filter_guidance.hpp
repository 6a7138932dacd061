// Private to libsafety: fg-hocbf's guidance in the filter loop (filter.hpp): the planned detour
// (guidance_plan.hpp) built from the reference, and the nominal F'_no of each period.
#pragma once
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "formats/trajectory_csv.hpp"
#include "geometry/superellipsoid.hpp"
#include "safety/filter.hpp"
#include "safety/guidance.hpp"
#include "safety/guidance_plan.hpp"

namespace fg {

// The reference's moving time: real time t (s) less the time spent in dwells (grid steps over
// which the reference does not move). The plan is made on the reference with its dwells removed,
// so a dwell neither freezes nor shifts the planned detour: during a dwell the plan's time stands
// still, and the detour is the same function of the path as without the dwell.
struct MovingTime {
  std::vector<double> grid, moving;  // per planning-grid point: real and moving time (s)
  bool identity = true;              // no dwell: moving time = t
  double operator()(double t, std::size_t& cursor) const;
  // The earliest real time at moving time m (s): where a plan time is reported.
  double real(double m) const;
};

// The plan's state between steps: its clock (guidance_plan.hpp 4) and the moving-time cursor.
struct PlanState {
  std::size_t cursor = 0, moving_cursor = 0;
  double te = -std::numeric_limits<double>::infinity();
};

// The plan of a run and its time map.
struct FilterPlan {
  GuidancePlan plan;
  MovingTime time;
  // The targets (Reference::target; without that column, the last row): their rows' real times
  // [first, last] and their plan (moving) times, where the planned offset is zero
  // (guidance_plan.hpp 5). On a target's rows the plan is evaluated at its pin, not on the tip's
  // clock: the guided nominal there is the reference's own.
  struct TargetRows {
    int id = 0;
    double first = 0.0, last = 0.0, pin = 0.0;
  };
  std::vector<TargetRows> targets;
};

// One line per detour a target cut or dropped (guidance_plan.hpp 5), times real (s); empty
// when none: the caller reports them (never silently).
std::vector<std::string> plan_target_notes(const std::vector<PlannedDetour>& detours);

// F'_no: the tracking force Fno of eq. 20 plus, for fg-hocbf, the guidance (the plan when given,
// else eqs. 15-19 of `guidance`); with `slew`, the guidance through the rate limit
// FilterOptions::guide_slew, guide_applied carrying it between steps. tip_mobility: B of the tip
// state (1/kg). s: the sample (t, p, p_ref, v_ref).
Eigen::Vector3d guided_nominal(const FilterSample& s, const Eigen::Vector3d& Fno, ForceGuidance& guidance,
                               const FilterPlan* plan, PlanState& ps, const Eigen::Matrix3d& tip_mobility, bool slew,
                               double dt, const FilterOptions& opt, Eigen::Vector3d& guide_applied);

// The planner's inputs (guidance_plan.hpp): the reference on its grid with its dwells removed
// (MovingTime), the tip (grown by the clearance) and the extra bodies rigid with the tool
// (relative to the tip at the start pose).
FilterPlan make_plan(const std::vector<SuperEllipsoid>& envelope, const Reference& ref,
                       const std::vector<PlanBody>& tool_bodies, double clearance, const FilterOptions& opt);

}  // namespace fg

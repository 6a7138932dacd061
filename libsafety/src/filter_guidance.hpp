// Private to libsafety: fg-hocbf's guidance in the filter loop (filter.hpp): the planned detour
// (guidance_plan.hpp) built from the reference, and the nominal F'_no of each period.
#pragma once
#include <Eigen/Core>
#include <limits>
#include <vector>

#include "formats/trajectory_csv.hpp"
#include "geometry/superellipsoid.hpp"
#include "safety/filter.hpp"
#include "safety/guidance.hpp"
#include "safety/guidance_plan.hpp"

namespace fg {

// The plan's state between steps: its clock (guidance_plan.hpp 4).
struct PlanState {
  std::size_t cursor = 0;
  double te = -std::numeric_limits<double>::infinity();
};

// F'_no: the tracking force Fno of eq. 20 plus, for fg-hocbf, the guidance (the plan when given,
// else eqs. 15-19 of `guidance`); with `slew`, the guidance through the rate limit
// FilterOptions::guide_slew, guide_applied carrying it between steps. tip_mobility: B of the tip
// state (1/kg). s: the sample (t, p, p_ref, v_ref).
Eigen::Vector3d guided_nominal(const FilterSample& s, const Eigen::Vector3d& Fno, ForceGuidance& guidance,
                               const GuidancePlan* plan, PlanState& ps, const Eigen::Matrix3d& tip_mobility, bool slew,
                               double dt, const FilterOptions& opt, Eigen::Vector3d& guide_applied);

// The planner's inputs (guidance_plan.hpp): the reference on its grid, the tip (grown by the
// clearance) and the extra bodies rigid with the tool (relative to the tip at the start pose).
GuidancePlan make_plan(const std::vector<SuperEllipsoid>& envelope, const Reference& ref,
                       const std::vector<PlanBody>& tool_bodies, double clearance, const FilterOptions& opt);

}  // namespace fg

#include "safety/controller.hpp"

#include <stdexcept>

#include "formats/error.hpp"
#include "formats/io.hpp"
#include "franka_controller.hpp"
#include "safety/franka_state.hpp"
#include "point_controller.hpp"

namespace fg {

namespace {
std::string vec3_string(const Eigen::Vector3d& p) {
  return "[" + format_double(p.x()) + ", " + format_double(p.y()) + ", " + format_double(p.z()) + "] m";
}
}  // namespace

double tip_clearance(const Robot& robot, const FilterOptions& opt) {
  if (opt.clearance >= 0.0) return opt.clearance;
  return dynamic_cast<const FrankaRobot*>(&robot) ? opt.whole_body.tool_radius + opt.whole_body.clearance : 0.0;
}

std::unique_ptr<Controller> make_controller(Robot& robot, const std::vector<SuperEllipsoid>& envelope,
                                            const std::vector<SuperEllipsoid>& barrier_sets, const Reference& ref,
                                            const std::string& name, const FilterOptions& opt, double clearance,
                                            FilterResult& res) {
  FrankaRobot* franka = dynamic_cast<FrankaRobot*>(&robot);
  const Eigen::Vector3d p0(ref.x[0], ref.y[0], ref.z[0]);
  if (!franka) {
    if (opt.start_q.size() > 0) throw std::invalid_argument("the start configuration needs the Franka");
    robot.reset(p0);
    return std::make_unique<PointController>(robot, envelope, barrier_sets, opt);
  }
  const FrankaModel& model = franka->model();
  if (opt.start_q.size() > 0) {  // the given configuration: its tip must be the first row's point
    if (opt.start_q.size() != 7) throw std::invalid_argument("the start configuration needs 7 joint angles");
    const Vector7d q0 = opt.start_q.head<7>();
    for (int i = 0; i < 7; ++i)
      if (!(q0[i] >= model.q_min[i] && q0[i] <= model.q_max[i]))
        throw InputError("start configuration: q" + std::to_string(i + 1) + " = " + format_double(q0[i]) +
                         " rad is outside [" + format_double(model.q_min[i]) + ", " + format_double(model.q_max[i]) +
                         "]");
    FrankaState st(model);
    update_franka_state(model, q0, Vector7d::Zero(), st, FrankaUpdate::kinematics);
    const double d = (st.tip_position - p0).norm();
    if (!(d <= 1e-3))
      throw InputError(name + ": row 1: the start configuration puts the tip at " + vec3_string(st.tip_position) +
                       ", " + format_double(d) + " m from the row's " + vec3_string(p0) + " (more than 1 mm)");
    check_reference_reachable(model, ref, name, st.tip_rotation);
    franka->set_state(q0, Vector7d::Zero());
    franka->set_posture_target(q0);  // the null space keeps the posture the user chose
  } else if (ref.has_axis) {  // IK along the first row's axis
    FrankaState ready(model);
    update_franka_state(model, model.q_ready, Vector7d::Zero(), ready, FrankaUpdate::kinematics);
    const Eigen::Matrix3d R0 = rotation_with_tool_axis(ready.tip_rotation, Eigen::Vector3d(ref.ax[0], ref.ay[0], ref.az[0]));
    check_reference_reachable(model, ref, name, R0);
    franka->reset(p0, R0);
    franka->set_posture_target(franka->state().q);  // the posture of the oriented start, not q_ready's
  } else {
    check_reference_reachable(model, ref, name, Eigen::Matrix3d::Zero());
    franka->reset(p0);
  }
  return std::make_unique<FrankaController>(*franka, envelope, barrier_sets, opt, clearance, name, res);
}

}  // namespace fg

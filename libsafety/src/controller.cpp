#include "safety/controller.hpp"

#include "franka_controller.hpp"
#include "point_controller.hpp"

namespace fg {

double tip_clearance(const Robot& robot, const FilterOptions& opt) {
  if (opt.clearance >= 0.0) return opt.clearance;
  return dynamic_cast<const FrankaRobot*>(&robot) ? opt.whole_body.tool_radius + opt.whole_body.clearance : 0.0;
}

std::unique_ptr<Controller> make_controller(Robot& robot, const std::vector<SuperEllipsoid>& envelope,
                                            const std::vector<SuperEllipsoid>& barrier_sets, const Reference& ref,
                                            const std::string& name, const FilterOptions& opt, double clearance,
                                            FilterResult& res) {
  FrankaRobot* franka = dynamic_cast<FrankaRobot*>(&robot);
  if (franka) check_reference_reachable(franka->model(), ref, name);
  robot.reset(Eigen::Vector3d(ref.x[0], ref.y[0], ref.z[0]));
  if (franka) return std::make_unique<FrankaController>(*franka, envelope, barrier_sets, opt, clearance, name, res);
  return std::make_unique<PointController>(robot, envelope, barrier_sets, opt);
}

}  // namespace fg

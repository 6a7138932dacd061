#include "franka_arm.hpp"

#include <memory>

#include "formats/error.hpp"
#include "safety/body_capsules_at.hpp"
#include "safety/whole_body_rows.hpp"

namespace fg::plot_tool {

double default_tool_length() { return WholeBodyOptions{}.tool_length; }
double default_tool_radius() { return WholeBodyOptions{}.tool_radius; }

ArmKinematics franka_kinematics(double tool_length, double tool_radius) {
  FrankaModelOptions mo;
  mo.tool_offset = Eigen::Vector3d(0.0, 0.0, tool_length);
  auto model = std::make_shared<const FrankaModel>(make_franka_model(mo));
  auto capsules = std::make_shared<const std::vector<BodyCapsule>>(franka_body_capsules(tool_length, tool_radius));
  return [model, capsules](const std::vector<double>& q, ArmPose& pose) {
    if (q.size() != 7)
      throw InputError("the Franka has 7 joints, the trajectory has " + std::to_string(q.size()) + " q columns");
    const Vector7d qv = Eigen::Map<const Vector7d>(q.data());
    FrankaFrames frames;
    franka_frames(*model, qv, frames);
    pose.tip = frames.point(8, model->options.tool_offset);
    pose.tool_axes = frames.R[8];
    pose.bodies.clear();
    for (const WorldCapsule& c : body_capsules_at(frames, *capsules)) pose.bodies.push_back({c.name, c.a, c.b, c.radius});
  };
}

}  // namespace fg::plot_tool

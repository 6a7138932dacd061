// The Franka's body capsules (franka_bodies.hpp) placed in the base frame at one configuration:
// what a picture of the arm needs (fg-plot arm, the endoscope's camera) without its own FK.
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "safety/franka_bodies.hpp"
#include "safety/franka_model.hpp"

namespace fg {

// A capsule in the base frame: segment [a, b] (m) and every point within radius (m) of it.
struct WorldCapsule {
  std::string name;  // the BodyCapsule's name ("tool", "link7a", ...)
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

// Each capsule's end points mapped by its frame's pose in `frames` (franka_frames), radius and
// name kept, in the order given. Throws std::invalid_argument for a frame outside 0..8.
std::vector<WorldCapsule> body_capsules_at(const FrankaFrames& frames, const std::vector<BodyCapsule>& capsules);

// The same at joint angles q (rad): franka_frames(model, q) first. The "tool" capsule of
// franka_body_capsules(L, r) ends at the model's tool tip when model.options.tool_offset = (0, 0, L).
std::vector<WorldCapsule> body_capsules_at(const FrankaModel& model, const Vector7d& q,
                                           const std::vector<BodyCapsule>& capsules);

}  // namespace fg

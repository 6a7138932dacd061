#include "safety/body_capsules_at.hpp"

#include <stdexcept>

namespace fg {

std::vector<WorldCapsule> body_capsules_at(const FrankaFrames& frames, const std::vector<BodyCapsule>& capsules) {
  std::vector<WorldCapsule> out;
  out.reserve(capsules.size());
  for (const BodyCapsule& c : capsules) {
    if (c.frame < 0 || c.frame > 8)
      throw std::invalid_argument("body_capsules_at: capsule '" + c.name + "' has frame " +
                                  std::to_string(c.frame) + ", expected 0..8");
    out.push_back(WorldCapsule{c.name, frames.point(c.frame, c.a), frames.point(c.frame, c.b), c.radius});
  }
  return out;
}

std::vector<WorldCapsule> body_capsules_at(const FrankaModel& model, const Vector7d& q,
                                           const std::vector<BodyCapsule>& capsules) {
  FrankaFrames frames;
  franka_frames(model, q, frames);
  return body_capsules_at(frames, capsules);
}

}  // namespace fg

// body_capsules_at.hpp: the tool capsule ends at FrankaState's tip, every capsule keeps its
// length, radius and name (a rigid map), links sit on their own frames, bad frames are refused.
#include "safety/body_capsules_at.hpp"

#include <gtest/gtest.h>

#include <random>

#include "safety/franka_state.hpp"

namespace {

TEST(BodyCapsulesAt, ToolEndsAtTheTipAndCapsulesAreRigid) {
  for (double L : {0.10, 0.25}) {
    fg::FrankaModelOptions mo;
    mo.tool_offset = Eigen::Vector3d(0, 0, L);
    const fg::FrankaModel m = fg::make_franka_model(mo);
    const std::vector<fg::BodyCapsule> caps = fg::franka_body_capsules(L, 0.004);
    fg::FrankaState s(m);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> U(0.1, 0.9);
    for (int trial = 0; trial < 30; ++trial) {
      fg::Vector7d q;
      for (int i = 0; i < 7; ++i) q[i] = m.q_min[i] + U(rng) * (m.q_max[i] - m.q_min[i]);
      fg::update_franka_state(m, q, fg::Vector7d::Zero(), s, fg::FrankaUpdate::kinematics);
      const std::vector<fg::WorldCapsule> w = fg::body_capsules_at(m, q, caps);
      ASSERT_EQ(w.size(), caps.size());
      EXPECT_EQ(w[0].name, "tool");
      EXPECT_LT((w[0].b - s.tip_position).norm(), 1e-12);
      // The shaft runs along the flange z axis (the camera's viewing axis).
      EXPECT_LT(((w[0].b - w[0].a).normalized() - s.tip_rotation.col(2)).norm(), 1e-12);
      for (std::size_t i = 0; i < caps.size(); ++i) {
        EXPECT_EQ(w[i].name, caps[i].name);
        EXPECT_EQ(w[i].radius, caps[i].radius);
        EXPECT_NEAR((w[i].b - w[i].a).norm(), (caps[i].b - caps[i].a).norm(), 1e-12) << caps[i].name;
      }
    }
  }
}

TEST(BodyCapsulesAt, LinksSitOnTheirFrames) {
  const fg::FrankaModel m = fg::make_franka_model();
  fg::FrankaFrames fr;
  fg::franka_frames(m, m.q_ready, fr);
  const std::vector<fg::BodyCapsule> caps = fg::franka_body_capsules(0.1, 0.004);
  const std::vector<fg::WorldCapsule> w = fg::body_capsules_at(fr, caps);
  for (std::size_t i = 0; i < caps.size(); ++i) {
    // The capsule's mid-point, mapped back into its frame, is where franka_bodies puts it.
    const Eigen::Vector3d mid = 0.5 * (w[i].a + w[i].b);
    const Eigen::Vector3d local = fr.R[caps[i].frame].transpose() * (mid - fr.o[caps[i].frame]);
    EXPECT_LT((local - 0.5 * (caps[i].a + caps[i].b)).norm(), 1e-12) << caps[i].name;
  }
  // At the ready pose the flange z axis points straight down: the shaft hangs below the flange.
  EXPECT_LT((w[0].b - w[0].a - Eigen::Vector3d(0, 0, -0.1)).norm(), 1e-9);
  std::vector<fg::BodyCapsule> bad = caps;
  bad[2].frame = 9;
  EXPECT_THROW(fg::body_capsules_at(fr, bad), std::invalid_argument);
}

}  // namespace

// Private: the KDL solvers and buffers behind FrankaState. The chain is copied first, so the
// solvers (which keep a reference to it) never see a moved or destroyed model.
#pragma once
#include <Eigen/Cholesky>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntarrayvel.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>
#include <vector>

#include "safety/franka_state.hpp"

namespace fg {

struct FrankaState::Solvers {
  explicit Solvers(const FrankaModel& model);
  KDL::Chain chain;
  KDL::ChainFkSolverPos_recursive fk;
  KDL::ChainJntToJacSolver jac;
  KDL::ChainJntToJacDotSolver jacdot;
  KDL::ChainDynParam dyn;
  KDL::ChainIdSolver_RNE rne;
  KDL::JntArray q, dq, zero, out;
  KDL::JntArrayVel qv;
  KDL::Jacobian J;
  KDL::JntSpaceInertiaMatrix M;
  KDL::Wrenches wrenches;
  KDL::Frame frame;
  KDL::Twist twist;
  Eigen::LLT<Matrix7d> llt;

  // Articulated-body forward dynamics (franka_forward_dynamics): per moving body, its spatial
  // inertia about its own frame origin (fixed child segments merged in) and its joint axis,
  // angular-first spatial vectors, in the body's (segment tip) frame.
  using Matrix6d = Eigen::Matrix<double, 6, 6>;
  using Vector6d = Eigen::Matrix<double, 6, 1>;
  std::vector<const KDL::Segment*> moving;  // the 7 joint segments, base to tip
  std::vector<Matrix6d> body_inertia;
  std::vector<Vector6d> joint_axis;
  Vector6d base_acceleration;  // -gravity (the base accelerates upward)

  // The recursive algorithms of franka_state.cpp use the chain's structure, checked when the
  // Solvers are built: body i sits in its parent at pose (joint_rotation[i] RotZ(q_i),
  // joint_origin[i]), and its joint axis is the body's own z axis through its origin
  // (joint_axis[i] = [0 0 1 0 0 0]); the tool tip is fixed in body 7 at (tip_rotation, tip_offset).
  static constexpr int kJoints = 7;
  Eigen::Matrix3d joint_rotation[kJoints];
  Eigen::Vector3d joint_origin[kJoints];
  Eigen::Matrix3d tip_rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d tip_offset = Eigen::Vector3d::Zero();
};

}  // namespace fg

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
};

}  // namespace fg

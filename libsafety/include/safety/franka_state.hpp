// Per-step scratch space for a FrankaModel: kinematics and dynamics at one joint state,
// allocated once (KDL solvers and buffers), reused by update_franka_state() without allocating.
// All quantities in the base frame, SI units; Jacobians are at the tool tip, reference frame =
// base, reference point = tool tip (KDL's hybrid representation).
#pragma once
#include <Eigen/Core>
#include <memory>

#include "safety/franka_model.hpp"

namespace fg {

struct FrankaState {
  explicit FrankaState(const FrankaModel& model);
  ~FrankaState();
  FrankaState(FrankaState&&) noexcept;
  FrankaState& operator=(FrankaState&&) noexcept;

  Vector7d q = Vector7d::Zero();   // rad
  Vector7d dq = Vector7d::Zero();  // rad/s

  Eigen::Vector3d tip_position = Eigen::Vector3d::Zero();               // m
  Eigen::Matrix3d tip_rotation = Eigen::Matrix3d::Identity();           // columns: tool axes in base
  Eigen::Matrix<double, 6, 7> J = Eigen::Matrix<double, 6, 7>::Zero();  // rows 0-2 linear, 3-5 angular
  Eigen::Vector<double, 6> dJdq = Eigen::Vector<double, 6>::Zero();     // (dJ/dt) dq, m/s^2 and rad/s^2
  Matrix7d M = Matrix7d::Identity();                                    // joint-space mass matrix, kg m^2
  Vector7d Cdq = Vector7d::Zero();  // Coriolis and centrifugal torque C(q,dq) dq, N m
  Vector7d g = Vector7d::Zero();    // gravity torque (tau that holds the arm still), N m

  // Position rows of J: the 3x7 translational tip Jacobian.
  Eigen::Block<const Eigen::Matrix<double, 6, 7>, 3, 7> Jp() const { return J.topRows<3>(); }

  // KDL solvers and buffers (implementation detail; own a copy of the chain).
  struct Solvers;
  std::unique_ptr<Solvers> solvers;
};

// What update_franka_state computes. Kinematics = tip pose and J; the rest adds dJ dq, M, C dq, g.
enum class FrankaUpdate { kinematics, full };

// Sets s.q, s.dq and recomputes every quantity above at (q, dq), by the recursive algorithms
// (forward kinematics, Newton-Euler for C dq, g and dJ dq, composite rigid bodies for M) on the
// chain's body data, without allocating: about 4x faster than KDL's solvers, which it matches to
// rounding (franka_model_test).
void update_franka_state(const FrankaModel& model, const Vector7d& q, const Vector7d& dq, FrankaState& s,
                         FrankaUpdate what = FrankaUpdate::full);

// The same quantities from orocos-kdl's solvers (ChainFkSolverPos_recursive, ChainJntToJacSolver,
// ChainJntToJacDotSolver, ChainDynParam): the reference the tests compare against. Throws
// std::runtime_error if a KDL solver reports an error (cannot happen for make_franka_model).
void update_franka_state_kdl(const FrankaModel& model, const Vector7d& q, const Vector7d& dq, FrankaState& s,
                             FrankaUpdate what = FrankaUpdate::full);

// Forward dynamics for the simulator: joint acceleration M(q)^-1 (tau - C(q,dq) dq - g(q))
// (rad/s^2; tau in N m), by Featherstone's articulated-body algorithm on the same chain (O(n),
// about half the cost of RNE + mass matrix + Cholesky). Uses s only for its constant data;
// does not change s's published quantities.
Vector7d franka_forward_dynamics(const FrankaModel& model, const Vector7d& q, const Vector7d& dq,
                                 const Vector7d& tau, FrankaState& s);

}  // namespace fg

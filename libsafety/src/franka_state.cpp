#include "safety/franka_state.hpp"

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
#include <stdexcept>
#include <string>

#include "franka_state_solvers.hpp"

namespace fg {

namespace {
KDL::Vector kdl_vec(const Eigen::Vector3d& v) { return KDL::Vector(v.x(), v.y(), v.z()); }

void check(int rc, const char* what) {
  if (rc < 0) throw std::runtime_error(std::string("update_franka_state: KDL ") + what + " failed, code " + std::to_string(rc));
}
}  // namespace

FrankaState::Solvers::Solvers(const FrankaModel& model)
    : chain(*model.chain),
      fk(chain),
      jac(chain),
      jacdot(chain),
      dyn(chain, kdl_vec(model.options.gravity)),
      rne(chain, kdl_vec(model.options.gravity)),
      q(chain.getNrOfJoints()),
      dq(chain.getNrOfJoints()),
      zero(chain.getNrOfJoints()),
      out(chain.getNrOfJoints()),
      qv(chain.getNrOfJoints()),
      J(chain.getNrOfJoints()),
      M(chain.getNrOfJoints()),
      wrenches(chain.getNrOfSegments(), KDL::Wrench::Zero()) {
  KDL::SetToZero(zero);
}

FrankaState::FrankaState(const FrankaModel& model) : solvers(std::make_unique<Solvers>(model)) {}
FrankaState::~FrankaState() = default;
FrankaState::FrankaState(FrankaState&&) noexcept = default;
FrankaState& FrankaState::operator=(FrankaState&&) noexcept = default;

void update_franka_state(const FrankaModel& model, const Vector7d& q, const Vector7d& dq, FrankaState& s,
                         FrankaUpdate what) {
  (void)model;
  FrankaState::Solvers& k = *s.solvers;
  s.q = q;
  s.dq = dq;
  k.q.data = q;
  k.dq.data = dq;
  check(k.fk.JntToCart(k.q, k.frame), "forward kinematics");
  s.tip_position = Eigen::Vector3d(k.frame.p.x(), k.frame.p.y(), k.frame.p.z());
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) s.tip_rotation(r, c) = k.frame.M(r, c);
  check(k.jac.JntToJac(k.q, k.J), "Jacobian");
  s.J = k.J.data;
  if (what == FrankaUpdate::kinematics) return;

  k.qv.q = k.q;
  k.qv.qdot = k.dq;
  check(k.jacdot.JntToJacDot(k.qv, k.twist), "Jacobian derivative");
  s.dJdq << k.twist.vel.x(), k.twist.vel.y(), k.twist.vel.z(), k.twist.rot.x(), k.twist.rot.y(), k.twist.rot.z();
  check(k.dyn.JntToMass(k.q, k.M), "mass matrix");
  s.M = k.M.data;
  check(k.dyn.JntToCoriolis(k.q, k.dq, k.out), "Coriolis");
  s.Cdq = k.out.data;
  check(k.dyn.JntToGravity(k.q, k.out), "gravity");
  s.g = k.out.data;
}

Vector7d franka_forward_dynamics(const FrankaModel& model, const Vector7d& q, const Vector7d& dq,
                                 const Vector7d& tau, FrankaState& s) {
  (void)model;
  FrankaState::Solvers& k = *s.solvers;
  k.q.data = q;
  k.dq.data = dq;
  // One RNE pass with zero acceleration gives the bias C(q,dq) dq + g(q).
  check(k.rne.CartToJnt(k.q, k.dq, k.zero, k.wrenches, k.out), "inverse dynamics");
  check(k.dyn.JntToMass(k.q, k.M), "mass matrix");
  k.llt.compute(k.M.data);
  return k.llt.solve(tau - k.out.data);
}

}  // namespace fg

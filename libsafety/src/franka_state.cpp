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
using Matrix6d = FrankaState::Solvers::Matrix6d;
using Vector6d = FrankaState::Solvers::Vector6d;

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

// Spatial inertia about the frame origin, angular first: [I_o, m[c]x; m[c]x^T, m 1].
Matrix6d spatial_inertia(const KDL::RigidBodyInertia& rbi) {
  const double m = rbi.getMass();
  const Eigen::Vector3d c(rbi.getCOG().x(), rbi.getCOG().y(), rbi.getCOG().z());
  const KDL::RotationalInertia Io = rbi.getRotationalInertia();  // about the frame origin
  Matrix6d I = Matrix6d::Zero();
  for (int a = 0; a < 3; ++a) {
    const KDL::Vector col = Io * KDL::Vector(a == 0, a == 1, a == 2);
    I.block<3, 1>(0, a) = Eigen::Vector3d(col.x(), col.y(), col.z());
  }
  I.block<3, 3>(0, 3) = m * skew(c);
  I.block<3, 3>(3, 0) = m * skew(c).transpose();
  I.block<3, 3>(3, 3) = m * Eigen::Matrix3d::Identity();
  return I;
}

// Motion cross product matrix v x (angular first); the force one is -crm(v)^T.
Matrix6d crm(const Vector6d& v) {
  Matrix6d X = Matrix6d::Zero();
  X.block<3, 3>(0, 0) = skew(v.head<3>());
  X.block<3, 3>(3, 0) = skew(v.tail<3>());
  X.block<3, 3>(3, 3) = skew(v.head<3>());
  return X;
}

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
  // Merge fixed segments into the moving body before them (flange and tool into link 7).
  KDL::Frame fixed_from_body = KDL::Frame::Identity();
  for (unsigned i = 0; i < chain.getNrOfSegments(); ++i) {
    const KDL::Segment& seg = chain.getSegment(i);
    if (seg.getJoint().getType() != KDL::Joint::Fixed) {
      moving.push_back(&seg);
      body_inertia.push_back(spatial_inertia(seg.getInertia()));
      // Joint twist for unit rate, in the segment tip frame (constant for a revolute joint).
      const KDL::Vector ax = seg.getJoint().JointAxis(), org = seg.getJoint().JointOrigin();
      const KDL::Twist t = seg.pose(0.0).Inverse() * KDL::Twist(org * ax, ax);
      Vector6d S;
      S << t.rot.x(), t.rot.y(), t.rot.z(), t.vel.x(), t.vel.y(), t.vel.z();
      joint_axis.push_back(S);
      fixed_from_body = KDL::Frame::Identity();
    } else {
      if (moving.empty()) throw std::logic_error("FrankaState: fixed segment before the first joint");
      fixed_from_body = fixed_from_body * seg.pose(0.0);
      body_inertia.back() += spatial_inertia(fixed_from_body * seg.getInertia());
    }
  }
  base_acceleration << 0, 0, 0, -model.options.gravity.x(), -model.options.gravity.y(), -model.options.gravity.z();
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
  // Featherstone's articulated-body algorithm, O(n): cheaper than RNE + CRBA + Cholesky, and
  // tested against M^-1 (tau - C dq - g) from KDL's ChainDynParam (franka_model_test).
  const FrankaState::Solvers& k = *s.solvers;
  constexpr int n = 7;
  Matrix6d X[n], IA[n];
  Vector6d v[n], c[n], pA[n], U[n];
  double D[n], u[n];
  for (int i = 0; i < n; ++i) {
    const KDL::Frame T = k.moving[i]->pose(q[i]);  // body i in its parent
    Eigen::Matrix3d R;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) R(a, b) = T.M(a, b);
    const Eigen::Vector3d p(T.p.x(), T.p.y(), T.p.z());
    // Motion transform parent -> body: [R^T, 0; -R^T [p]x, R^T].
    X[i].setZero();
    X[i].block<3, 3>(0, 0) = R.transpose();
    X[i].block<3, 3>(3, 3) = R.transpose();
    X[i].block<3, 3>(3, 0) = -R.transpose() * skew(p);
    const Vector6d vJ = k.joint_axis[i] * dq[i];
    v[i] = i > 0 ? Vector6d(X[i] * v[i - 1] + vJ) : vJ;
    c[i] = crm(v[i]) * vJ;
    IA[i] = k.body_inertia[i];
    pA[i] = -crm(v[i]).transpose() * (k.body_inertia[i] * v[i]);
  }
  for (int i = n - 1; i >= 0; --i) {
    U[i] = IA[i] * k.joint_axis[i];
    D[i] = k.joint_axis[i].dot(U[i]);
    u[i] = tau[i] - k.joint_axis[i].dot(pA[i]);
    if (i > 0) {
      const Matrix6d Ia = IA[i] - U[i] * U[i].transpose() / D[i];
      const Vector6d pa = pA[i] + Ia * c[i] + U[i] * (u[i] / D[i]);
      IA[i - 1].noalias() += X[i].transpose() * Ia * X[i];
      pA[i - 1].noalias() += X[i].transpose() * pa;
    }
  }
  Vector7d ddq;
  Vector6d a = k.base_acceleration;
  for (int i = 0; i < n; ++i) {
    a = X[i] * a + c[i];
    ddq[i] = (u[i] - U[i].dot(a)) / D[i];
    a += k.joint_axis[i] * ddq[i];
  }
  return ddq;
}

}  // namespace fg

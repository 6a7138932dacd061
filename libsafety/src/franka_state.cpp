#include "safety/franka_state.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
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

KDL::Vector kdl_vec(const Eigen::Vector3d& v) { return KDL::Vector(v.x(), v.y(), v.z()); }

void check(int rc, const char* what) {
  if (rc < 0)
    throw std::runtime_error(std::string("update_franka_state: KDL ") + what + " failed, code " +
                             std::to_string(rc));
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
  base_acceleration << 0, 0, 0, -model.options.gravity.x(), -model.options.gravity.y(),
      -model.options.gravity.z();

  // The structure the recursive algorithms rely on (see franka_state_solvers.hpp).
  if (static_cast<int>(moving.size()) != kJoints) throw std::logic_error("FrankaState: expected 7 joints");
  auto rot = [](const KDL::Rotation& R) {
    Eigen::Matrix3d M;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) M(a, b) = R(a, b);
    return M;
  };
  for (int i = 0; i < kJoints; ++i) {
    const KDL::Frame f0 = moving[i]->pose(0.0);
    joint_rotation[i] = rot(f0.M);
    joint_origin[i] = Eigen::Vector3d(f0.p.x(), f0.p.y(), f0.p.z());
    Vector6d ez;
    ez << 0, 0, 1, 0, 0, 0;
    const double qt = 0.7;
    const KDL::Frame ft = moving[i]->pose(qt);
    const Eigen::Matrix3d Rz = Eigen::AngleAxisd(qt, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    if ((joint_axis[i] - ez).cwiseAbs().maxCoeff() > 1e-12 ||
        (rot(ft.M) - joint_rotation[i] * Rz).cwiseAbs().maxCoeff() > 1e-12 ||
        (Eigen::Vector3d(ft.p.x(), ft.p.y(), ft.p.z()) - joint_origin[i]).cwiseAbs().maxCoeff() > 1e-12)
      throw std::logic_error("FrankaState: joint " + std::to_string(i + 1) +
                             " is not a revolute joint about its body's z axis");
  }
  tip_rotation = rot(fixed_from_body.M);
  tip_offset = Eigen::Vector3d(fixed_from_body.p.x(), fixed_from_body.p.y(), fixed_from_body.p.z());
}

FrankaState::FrankaState(const FrankaModel& model) : solvers(std::make_unique<Solvers>(model)) {}
FrankaState::~FrankaState() = default;
FrankaState::FrankaState(FrankaState&&) noexcept = default;
FrankaState& FrankaState::operator=(FrankaState&&) noexcept = default;

void update_franka_state_kdl(const FrankaModel& model, const Vector7d& q, const Vector7d& dq, FrankaState& s,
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
  s.dJdq << k.twist.vel.x(), k.twist.vel.y(), k.twist.vel.z(), k.twist.rot.x(), k.twist.rot.y(),
      k.twist.rot.z();
  check(k.dyn.JntToMass(k.q, k.M), "mass matrix");
  s.M = k.M.data;
  check(k.dyn.JntToCoriolis(k.q, k.dq, k.out), "Coriolis");
  s.Cdq = k.out.data;
  check(k.dyn.JntToGravity(k.q, k.out), "gravity");
  s.g = k.out.data;
}

// Spatial algebra in body coordinates, angular first (Featherstone 2008, ch. 2): the transform
// from a parent to body i is given by E = R_i^T and r = the body origin in the parent.
namespace {
struct Xform {
  Eigen::Matrix3d E;  // parent -> body rotation
  Eigen::Vector3d r;  // body origin in parent coordinates
};

Xform joint_xform(const FrankaState::Solvers& k, int i, double qi) {
  const double c = std::cos(qi), s = std::sin(qi);
  Eigen::Matrix3d Rz;
  Rz << c, -s, 0, s, c, 0, 0, 0, 1;
  return {(k.joint_rotation[i] * Rz).transpose(), k.joint_origin[i]};
}

// X m for a motion vector m = (w, v).
Vector6d xmotion(const Xform& X, const Vector6d& m) {
  Vector6d out;
  out.head<3>() = X.E * m.head<3>();
  out.tail<3>() = X.E * (m.tail<3>() - X.r.cross(m.head<3>()));
  return out;
}

// X^T f for a force f = (n, f) in body coordinates: the same force in parent coordinates.
Vector6d xforce_to_parent(const Xform& X, const Vector6d& f) {
  Vector6d out;
  out.tail<3>() = X.E.transpose() * f.tail<3>();
  out.head<3>() = X.E.transpose() * f.head<3>() + X.r.cross(out.tail<3>());
  return out;
}

// P += X^T I X: a symmetric spatial inertia I = [A B; B^T C] of body coordinates in parent
// coordinates, by 3x3 blocks (rotate, then shift the origin by r; S = [r]x):
//   A' = A + S B^T - B S - S C S,  B' = B + S C,  C' = C   (of the rotated blocks).
void add_inertia_to_parent(const Xform& X, const Matrix6d& I, Matrix6d& P) {
  const Eigen::Matrix3d Et = X.E.transpose();
  const Eigen::Matrix3d A = Et * I.block<3, 3>(0, 0) * X.E;
  const Eigen::Matrix3d B = Et * I.block<3, 3>(0, 3) * X.E;
  const Eigen::Matrix3d C = Et * I.block<3, 3>(3, 3) * X.E;
  const Eigen::Matrix3d S = skew(X.r);
  const Eigen::Matrix3d SC = S * C;
  const Eigen::Matrix3d SBt = S * B.transpose();
  const Eigen::Matrix3d Bp = B + SC;
  P.block<3, 3>(0, 0) += A + SBt + SBt.transpose() - SC * S;  // B S = -(S B^T)^T since S^T = -S
  P.block<3, 3>(0, 3) += Bp;
  P.block<3, 3>(3, 0) += Bp.transpose();
  P.block<3, 3>(3, 3) += C;
}

// v x m (motion cross product).
Vector6d cross_motion(const Vector6d& v, const Vector6d& m) {
  Vector6d out;
  out.head<3>() = v.head<3>().cross(m.head<3>());
  out.tail<3>() = v.head<3>().cross(m.tail<3>()) + v.tail<3>().cross(m.head<3>());
  return out;
}

// v x* f (force cross product).
Vector6d cross_force(const Vector6d& v, const Vector6d& f) {
  Vector6d out;
  out.head<3>() = v.head<3>().cross(f.head<3>()) + v.tail<3>().cross(f.tail<3>());
  out.tail<3>() = v.head<3>().cross(f.tail<3>());
  return out;
}
}  // namespace

void update_franka_state(const FrankaModel& model, const Vector7d& q, const Vector7d& dq, FrankaState& s,
                         FrankaUpdate what) {
  (void)model;
  // The quantities of update_franka_state_kdl by the recursive algorithms on the checked chain
  // structure (no KDL call, no allocation): FK and the hybrid Jacobian from the body poses;
  // C dq + dJ dq from one Newton-Euler pass at ddq = 0 without gravity, g from one with gravity
  // only (RNEA is linear in the base acceleration); M by the composite-rigid-body algorithm.
  // Agrees with the KDL solvers to rounding (franka_model_test).
  const FrankaState::Solvers& k = *s.solvers;
  constexpr int n = FrankaState::Solvers::kJoints;
  s.q = q;
  s.dq = dq;
  Xform X[n];
  Eigen::Matrix3d Rw[n];  // body i in the base
  Eigen::Vector3d pw[n];
  for (int i = 0; i < n; ++i) {
    X[i] = joint_xform(k, i, q[i]);
    if (i == 0) {
      Rw[i] = X[i].E.transpose();
      pw[i] = X[i].r;
    } else {
      Rw[i] = Rw[i - 1] * X[i].E.transpose();
      pw[i] = pw[i - 1] + Rw[i - 1] * X[i].r;
    }
  }
  s.tip_rotation = Rw[n - 1] * k.tip_rotation;
  s.tip_position = pw[n - 1] + Rw[n - 1] * k.tip_offset;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d z = Rw[i].col(2);
    s.J.block<3, 1>(0, i) = z.cross(s.tip_position - pw[i]);
    s.J.block<3, 1>(3, i) = z;
  }
  if (what == FrankaUpdate::kinematics) return;

  Vector6d v[n], a[n], ag[n], f[n], fg[n];
  for (int i = 0; i < n; ++i) {
    Vector6d vJ = Vector6d::Zero();
    vJ[2] = dq[i];
    v[i] = i > 0 ? Vector6d(xmotion(X[i], v[i - 1]) + vJ) : vJ;
    const Vector6d c = cross_motion(v[i], vJ);
    a[i] = i > 0 ? Vector6d(xmotion(X[i], a[i - 1]) + c) : c;
    ag[i] = xmotion(X[i], i > 0 ? ag[i - 1] : k.base_acceleration);
    f[i] = k.body_inertia[i] * a[i] + cross_force(v[i], k.body_inertia[i] * v[i]);
    fg[i] = k.body_inertia[i] * ag[i];
  }
  for (int i = n - 1; i >= 0; --i) {
    s.Cdq[i] = f[i][2];
    s.g[i] = fg[i][2];
    if (i > 0) {
      f[i - 1] += xforce_to_parent(X[i], f[i]);
      fg[i - 1] += xforce_to_parent(X[i], fg[i]);
    }
  }
  // dJ dq: the tip's classical acceleration at ddq = 0 (linear: spatial + w x v), in the base.
  const Xform Xt{k.tip_rotation.transpose(), k.tip_offset};
  const Vector6d vt = xmotion(Xt, v[n - 1]), at = xmotion(Xt, a[n - 1]);
  s.dJdq.head<3>() = s.tip_rotation * (at.tail<3>() + vt.head<3>().cross(vt.tail<3>()));
  s.dJdq.tail<3>() = s.tip_rotation * at.head<3>();

  // Composite-rigid-body algorithm.
  Matrix6d Ic[n];
  for (int i = 0; i < n; ++i) Ic[i] = k.body_inertia[i];
  for (int i = n - 1; i > 0; --i) add_inertia_to_parent(X[i], Ic[i], Ic[i - 1]);
  for (int i = 0; i < n; ++i) {
    Vector6d F = Ic[i].col(2);
    s.M(i, i) = F[2];
    for (int j = i; j > 0; --j) {
      F = xforce_to_parent(X[j], F);
      s.M(i, j - 1) = s.M(j - 1, i) = F[2];
    }
  }
}

Vector7d franka_forward_dynamics(const FrankaModel& model, const Vector7d& q, const Vector7d& dq,
                                 const Vector7d& tau, FrankaState& s) {
  (void)model;
  // Featherstone's articulated-body algorithm, O(n): cheaper than RNE + CRBA + Cholesky, and
  // tested against M^-1 (tau - C dq - g) from KDL's ChainDynParam (franka_model_test).
  // Joint motion subspace S = e_z (angular) in every body (checked in the Solvers).
  const FrankaState::Solvers& k = *s.solvers;
  constexpr int n = FrankaState::Solvers::kJoints;
  Xform X[n];
  Matrix6d IA[n];
  Vector6d v[n], c[n], pA[n], U[n];
  double D[n], u[n];
  for (int i = 0; i < n; ++i) {
    X[i] = joint_xform(k, i, q[i]);
    Vector6d vJ = Vector6d::Zero();
    vJ[2] = dq[i];
    v[i] = i > 0 ? Vector6d(xmotion(X[i], v[i - 1]) + vJ) : vJ;
    c[i] = cross_motion(v[i], vJ);
    IA[i] = k.body_inertia[i];
    pA[i] = cross_force(v[i], k.body_inertia[i] * v[i]);
  }
  for (int i = n - 1; i >= 0; --i) {
    U[i] = IA[i].col(2);
    D[i] = U[i][2];
    u[i] = tau[i] - pA[i][2];
    if (i > 0) {
      const Matrix6d Ia = IA[i] - U[i] * U[i].transpose() / D[i];
      const Vector6d pa = pA[i] + Ia * c[i] + U[i] * (u[i] / D[i]);
      add_inertia_to_parent(X[i], Ia, IA[i - 1]);
      pA[i - 1] += xforce_to_parent(X[i], pa);
    }
  }
  Vector7d ddq;
  Vector6d a = k.base_acceleration;
  for (int i = 0; i < n; ++i) {
    a = xmotion(X[i], a) + c[i];
    ddq[i] = (u[i] - U[i].dot(a)) / D[i];
    a[2] += ddq[i];
  }
  return ddq;
}

}  // namespace fg

#include "safety/franka_ik.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <stdexcept>
#include <vector>

namespace fg {
namespace {

// (position error, rotation vector from the current to the goal orientation), base frame.
Eigen::Matrix<double, 6, 1> pose_error(const KDL::Frame& f, const KDL::Frame& goal) {
  Eigen::Matrix3d R, Rg;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      R(a, b) = f.M(a, b);
      Rg(a, b) = goal.M(a, b);
    }
  const Eigen::AngleAxisd aa(Rg * R.transpose());  // via a quaternion: accurate near 0
  Eigen::Matrix<double, 6, 1> e;
  e << goal.p.x() - f.p.x(), goal.p.y() - f.p.y(), goal.p.z() - f.p.z(), aa.angle() * aa.axis();
  return e;
}

}  // namespace

FrankaIkResult solve_franka_ik(const FrankaModel& model, const Eigen::Vector3d& tip, const FrankaIkOptions& opt) {
  if (!tip.allFinite()) throw std::invalid_argument("solve_franka_ik: tip position is not finite");
  const KDL::Chain& chain = *model.chain;
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac(chain);
  KDL::Jacobian J(7);
  KDL::JntArray q(7), q_out(7);
  KDL::Frame f;

  KDL::Rotation R;
  if (opt.rotation.isZero(0.0)) {
    q.data = model.q_ready;
    fk.JntToCart(q, f);
    R = f.M;
  } else {
    R = KDL::Rotation(opt.rotation(0, 0), opt.rotation(0, 1), opt.rotation(0, 2), opt.rotation(1, 0), opt.rotation(1, 1),
                      opt.rotation(1, 2), opt.rotation(2, 0), opt.rotation(2, 1), opt.rotation(2, 2));
  }
  const KDL::Frame goal(R, KDL::Vector(tip.x(), tip.y(), tip.z()));

  // Unit weights: metres and radians are on similar scales for a 1 m arm.
  Eigen::Matrix<double, 6, 1> L = Eigen::Matrix<double, 6, 1>::Ones();
  KDL::ChainIkSolverPos_LMA lma(chain, L, 1e-14, opt.max_iterations, 1e-15);

  std::vector<Vector7d> seeds;
  if (opt.use_seed) seeds.push_back(opt.seed);
  seeds.push_back(model.q_ready);
  Vector7d turned = model.q_ready;
  turned[0] = std::clamp(std::atan2(tip.y(), tip.x()), model.q_min[0], model.q_max[0]);
  seeds.push_back(turned);

  FrankaIkResult best;
  best.position_error = INFINITY;
  for (const Vector7d& seed : seeds) {
    q.data = seed;
    lma.CartToJnt(q, goal, q_out);  // return code ignored: the FK check below decides
    // Wrap revolute angles into (-pi, pi] around the seed, so 2 pi multiples do not fail limits.
    for (int i = 0; i < 7; ++i) q_out(i) = seed[i] + std::remainder(q_out(i) - seed[i], 2.0 * M_PI);
    // KDL's orientation error (KDL::diff) reads angles below KDL::epsilon = 1e-6 as zero, so
    // LMA stops at about 1e-7 rad; a few damped Gauss-Newton steps with an exact error polish it.
    Eigen::Matrix<double, 6, 1> err;
    for (int it = 0; it < 8; ++it) {
      fk.JntToCart(q_out, f);
      err = pose_error(f, goal);
      if (err.norm() < 1e-14) break;
      jac.JntToJac(q_out, J);
      const Eigen::Matrix<double, 6, 6> JJt = J.data * J.data.transpose() + 1e-12 * Eigen::Matrix<double, 6, 6>::Identity();
      q_out.data += J.data.transpose() * JJt.ldlt().solve(err);
    }
    fk.JntToCart(q_out, f);
    err = pose_error(f, goal);
    FrankaIkResult r;
    r.q = q_out.data;
    r.position_error = err.head<3>().norm();
    r.orientation_error = err.tail<3>().norm();
    const bool converged =
        r.position_error <= opt.position_tolerance && r.orientation_error <= opt.orientation_tolerance;
    const bool in_limits = ((r.q - model.q_min).array() >= 0.0).all() && ((model.q_max - r.q).array() >= 0.0).all();
    r.status = !converged ? FrankaIkResult::Status::not_converged
               : in_limits ? FrankaIkResult::Status::ok
                           : FrankaIkResult::Status::joint_limits;
    if (r.status == FrankaIkResult::Status::ok) return r;
    if (opt.use_seed && &seed == &seeds.front()) continue;  // the extra seed's failures do not count
    // Keep the most useful failure: a converged one (joint limits) over a non-converged one.
    const bool better = (r.status == FrankaIkResult::Status::joint_limits &&
                         best.status != FrankaIkResult::Status::joint_limits) ||
                        (r.status == best.status && r.position_error < best.position_error);
    if (better) best = r;
  }
  return best;
}

}  // namespace fg

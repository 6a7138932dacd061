#include "filter_franka.hpp"

#include "formats/error.hpp"
#include "formats/io.hpp"
#include "safety/franka_ik.hpp"

#include <algorithm>

#include <cstdio>
#include <cstdlib>
namespace fg {
static std::string fmt(const Vector7d& v) { std::string s; for (int i = 0; i < 7; ++i) s += std::to_string(v[i]) + " "; return s; }

void check_reference_reachable(const FrankaModel& model, const Reference& ref, const std::string& name) {
  const std::size_t n = ref.t.size();
  const std::size_t stride = std::max<std::size_t>(1, n / 400);
  auto check = [&](std::size_t i) {
    const Eigen::Vector3d p(ref.x[i], ref.y[i], ref.z[i]);
    const FrankaIkResult ik = solve_franka_ik(model, p);
    if (ik.status != FrankaIkResult::Status::ok)
      throw InputError(name + ": row " + std::to_string(i + 1) + ": point [" + format_double(p.x()) + ", " +
                       format_double(p.y()) + ", " + format_double(p.z()) + "] m is out of the arm's reach (" +
                       (ik.status == FrankaIkResult::Status::joint_limits
                            ? "the tool-vertical IK solution breaks a joint limit"
                            : "no tool-vertical IK solution") +
                       ")");
  };
  for (std::size_t i = 0; i < n; i += stride) check(i);
  check(n - 1);
}

FrankaFilterSide::FrankaFilterSide(const std::vector<SuperEllipsoid>& envelope, FrankaRobot& robot,
                                   const FilterOptions& opt, double clearance, const std::string& name)
    : robot_(robot) {
  if (opt.whole_body.enabled) wb_ = std::make_unique<WholeBodyRows>(envelope, opt.whole_body, clearance);
  franka_frames(robot.model(), robot.state().q, frames_);
  tau_before_ = robot.state().g;  // at rest: the gravity-compensating torque
  tau_prev_ = tau_before_;
  ddq_prev_.setZero();
  if (wb_) {
    const BodyCheck c = wb_->check(frames_);
    if (c.inside)
      throw InputError(name + ": row 1: start pose has " + wb_->capsules()[c.inside_capsule].name +
                       " inside superellipsoids[" + std::to_string(c.inside_superellipsoid) + "] (grown by its radius " +
                       format_double(wb_->capsules()[c.inside_capsule].radius) + " m; sigma " +
                       format_double(c.inside_sigma) + ")");
  }
}

void FrankaFilterSide::begin_step() { franka_frames(robot_.model(), robot_.state().q, frames_); }

void FrankaFilterSide::check(FilterSample& s, FilterResult& res) const {
  if (!wb_) return;
  const BodyCheck c = wb_->check(frames_);
  const std::size_t n = wb_->capsules().size();
  if (res.body_min.size() != n) {
    res.body_min.assign(n, std::numeric_limits<double>::infinity());
    res.body_inside_samples.assign(n, 0);
    res.body_first_inside_t.assign(n, -1.0);
  }
  for (std::size_t i = 0; i < n; ++i) {
    res.body_min[i] = std::min(res.body_min[i], c.capsule_min[i]);
    if (c.capsule_inside[i] && res.body_inside_samples[i]++ == 0) res.body_first_inside_t[i] = s.t;
  }
  s.h_body_min = c.h_min;
  s.body_argmin = c.capsule;
  s.body_inside = c.inside;
  s.body_inside_capsule = c.inside_capsule;
  s.body_inside_superellipsoid = c.inside_superellipsoid;
  s.body_inside_sigma = c.inside_sigma;
}

int FrankaFilterSide::max_rows() const { return (wb_ ? wb_->pairs() : 0) + 84; }

std::string FrankaFilterSide::row_name(RowKind k, int index) const {
  if (k == RowKind::body && wb_)
    return wb_->capsules()[index / wb_->superellipsoids()].name + "/superellipsoids[" +
           std::to_string(index % wb_->superellipsoids()) + "]";
  return std::string(to_string(k)) + "[joint " + std::to_string(index + 1) + "]";
}

void FrankaFilterSide::rows(const FilterOptions& opt, double dt, ConstraintRows& out) {
  out.clear();
  const FrankaState& st = robot_.state();
  if (wb_)
    wb_->append_rows(frames_, st.dq, robot_.ddq_free(), robot_.ddq_per_force(), opt.barrier, opt.margin_floor,
                     opt.margin_gain, out);
  JointAffineModel m;
  m.q = st.q;
  m.dq = st.dq;
  m.ddq0 = robot_.ddq_free();
  m.tau0 = robot_.tau_task();
  m.Bq = robot_.ddq_per_force();
  m.Bt = st.J.topRows<3>().transpose();
  append_joint_limit_rows(robot_.model(), m, tau_prev_, ddq_prev_, dt, opt.joint_limits, out);
  if (std::getenv("FG_DEBUG_ROWS") && std::abs(robot_.time() - 0.536) < 1e-6) {
    std::fprintf(stderr, "q %s\ndq %s\nddq0 %s\nBq4 %g %g %g\ntau0 %s\n", fmt(m.q).c_str(), fmt(m.dq).c_str(), fmt(m.ddq0).c_str(),
                 m.Bq(3, 0), m.Bq(3, 1), m.Bq(3, 2), fmt(m.tau0).c_str());
  }
}

void FrankaFilterSide::commit(const ConstraintRows& rows, const Eigen::Vector3d& F) {
  if (wb_) wb_->commit(rows, F);
  const Vector7d tau = robot_.command(F);
  tau_prev_ = tau.cwiseMax(-robot_.model().tau_max).cwiseMin(robot_.model().tau_max);
  ddq_prev_ = robot_.ddq_free() + robot_.ddq_per_force() * F;
}

}  // namespace fg

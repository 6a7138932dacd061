// Private to libsafety: the point robot's controller (controller.hpp). The decision is the tip
// force F (N): the force QP of eq. 21 for fg-hocbf and hocbf,
//   minimise 1/2 ||F - F'_no||^2  (the squared norm: the same minimiser as eq. 21's norm)
//   s.t. one HOCBF row per super-ellipsoid's barrier set (barrier.hpp), with the sampled-data
//        margin (barrier_row_builder.hpp); the speed row; |F_i| <= force_limit.
// The speed row is a CBF of relative degree 1 on h_v = speed_limit^2 - |v|^2, linear in F:
// -2 v.(drift + B F) >= -speed_gain h_v. Rows are scaled to unit norm in F, so tolerances and the
// relaxed slack are in N. Infeasible: the relaxed QP with one slack s >= 0 on every barrier and
// speed row, min 1/2||F - F'||^2 + 1/2 slack_penalty s^2, the force box kept hard (always
// feasible); the step is reported infeasible. apf: F = clamp(F_no + F_rep, +-force_limit), no QP.
#pragma once
#include <vector>

#include "safety/barrier_row_builder.hpp"
#include "safety/controller.hpp"
#include "sample_verifier.hpp"

namespace fg {

class ForceQp {
 public:
  ForceQp(int nse, const FilterOptions& opt);
  // F for the nominal Fn at the tip state; c receives the QP's status and, when infeasible, why.
  Eigen::Vector3d solve(const TipState& tip, const Eigen::Vector3d& Fn, const std::vector<SuperEllipsoid>& bset,
                        const FilterOptions& opt, ControlCommand& c);

 private:
  int nse_, nb_;
  Eigen::MatrixXd A_, Ar_;
  Eigen::VectorXd b_, br_, f_, fr_;
  Eigen::MatrixXd Hr_;
  QpWorkspace ws_, wsr_;
  QpResult qr_, qrr_;
  QpOptions qo_;
  BarrierRowBuilder<3> rows_;
};

class PointController : public Controller {
 public:
  PointController(Robot& robot, const std::vector<SuperEllipsoid>& envelope,
                  const std::vector<SuperEllipsoid>& barrier_sets, const FilterOptions& opt);
  void begin_step(long, double, FilterResult&) override {}
  void set_tool_axis(const Eigen::Vector3d&) override {}
  ControlCommand command(const ControlInput& in) override;
  JointVector recorded_torque(const ControlCommand&) const override { return robot_.tau(); }
  double apply(const ControlCommand& c, double dt) override;
  bool slews_guidance() const override { return false; }
  std::vector<PlanBody> plan_bodies(const FilterOptions&) const override { return {}; }
  std::unique_ptr<BodyVerifier> body_verifier(const std::vector<SuperEllipsoid>&, const FilterOptions&,
                                              double) const override {
    return nullptr;
  }
  void finish(FilterResult&) const override {}

 private:
  Robot& robot_;
  const std::vector<SuperEllipsoid>& envelope_;
  const std::vector<SuperEllipsoid>& bset_;
  const FilterOptions& opt_;
  ForceQp qp_;
};

}  // namespace fg

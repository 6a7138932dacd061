#include "safety/whole_body_rows.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "formats/io.hpp"
#include "safety/segment_sigma.hpp"

namespace fg {

WholeBodyRows::WholeBodyRows(const std::vector<SuperEllipsoid>& envelope, const WholeBodyOptions& opt,
                             double tip_clearance)
    : caps_(franka_body_capsules(opt.tool_length, opt.tool_radius)),
      nse_(static_cast<int>(envelope.size())),
      cull_(opt.cull_distance),
      clearance_(opt.clearance),
      form_(opt.form),
      sliding_(opt.sliding_correction) {
  if (!(opt.cull_distance >= 0.0)) throw std::invalid_argument("WholeBodyRows: cull distance must be >= 0");
  if (!(opt.clearance >= 0.0) || !std::isfinite(opt.clearance))
    throw std::invalid_argument("WholeBodyRows: clearance must be finite and >= 0");
  tip_covers_tool_end_ = tip_clearance >= opt.tool_radius + opt.clearance;
  if (static_cast<int>(caps_.size()) > BodyCheck::kMaxCapsules) throw std::logic_error("WholeBodyRows: too many capsules");
  for (const auto& c : caps_)
    for (const auto& se : envelope) {
      grown_.push_back(offset_superellipsoid(se, c.radius + opt.clearance));
      gauge_factor_.push_back(segment_gauge_factor(grown_.back().exponent));
      s_min_.push_back(grown_.back().semi_axes.minCoeff());
    }
  const std::size_t n = grown_.size();
  checked_.assign(n, 0);
  check_ss_.resize(n);
  check_a_.resize(n);
  check_b_.resize(n);
  hint_.assign(n, -1.0);
}

double sliding_term(double hss, double hst, double s, double tau) {
  // h(s* + x, t + r) - h(s*, t + r) ~ hst r x + hss x^2 / 2 on x in [-s, 1 - s] (the axis): its
  // minimum over x at r = tau is the drop of the minimum below the fixed point's value; 2 drop / tau^2
  // as an acceleration. Unclamped it is hst^2 / hss for every tau.
  if (!(tau > 0.0) || hst == 0.0) return 0.0;
  const double lo = -s, hi = 1.0 - s;
  double x = hss > 0.0 ? -hst * tau / hss : (hst > 0.0 ? lo : hi);
  x = std::clamp(x, lo, hi);
  const double drop = -(hst * tau * x + 0.5 * std::max(hss, 0.0) * x * x);
  return std::max(drop, 0.0) * 2.0 / (tau * tau);
}

void accel_row_to_decision(BarrierRow& row, const Eigen::Vector3d& drift, const Eigen::Matrix<double, 3, 7>& B,
                           ConstraintRows::Row& a) {
  const double gd = row.a.dot(drift);
  a = B.transpose() * row.a;
  row.rhs -= gd;
  row.psi2_free += gd;
}

void WholeBodyRows::append_rows(const FrankaFrames& fr, const Vector7d& dq, const Vector7d& ddq0, const Matrix7d& Bq,
                                const BarrierOptions& bo, BarrierRowBuilder<7>& builder, int id_offset,
                                ConstraintRows& rows) {
  BarrierOptions bof = bo;
  bof.form = form_;
  FrankaOriginVelocities fv;  // shared by this step's rows (point_bias_acceleration)
  franka_origin_velocities(fr, dq, fv);
  for (int c = 0; c < static_cast<int>(caps_.size()); ++c) {
    const BodyCapsule& cap = caps_[c];
    const Eigen::Vector3d A = fr.point(cap.frame, cap.a), B = fr.point(cap.frame, cap.b);
    Eigen::Vector3d w = Eigen::Vector3d::Zero();  // angular velocity of the capsule's frame
    for (int j = 1; j <= std::min(cap.frame, 7); ++j) w += dq[j - 1] * fr.R[j].col(2);
    for (int i = 0; i < nse_; ++i) {
      const int k = c * nse_ + i;
      const SuperEllipsoid& se = grown_[k];
      // D_u from this state's check when it saw the same segment (the same bits), else anew.
      const bool same = du_valid_ && ends_[2 * c] == A && ends_[2 * c + 1] == B;
      const double du = same ? du_[k] : scaled_segment_distance(se, A, B);
      if (gauge_distance_lower_bound(du, gauge_factor_[k], s_min_[k]) > cull_ ||
          distance_lower_bound_at_scaled_distance(se, A, B, du, gauge_factor_[k]) > cull_)
        continue;
      // The row's point: the sample check's minimiser when it evaluated this pair at this state
      // (to 1e-10 of the axis), else found here to 1e-7.
      const bool reuse = checked_[k] && check_a_[k] == A && check_b_[k] == B;
      const SegmentSigma ss = reuse ? check_ss_[k] : segment_min_sigma(se, A, B, 1e-7, hint_[k]);
      hint_[k] = ss.s;
      if (c == 0 && tip_covers_tool_end_ && ss.s >= 1.0 - 1e-9) continue;  // the tip row
      const Eigen::Matrix<double, 3, 7> J = point_jacobian(fr, cap.frame, ss.p);
      TipState ts;  // acceleration form: drift 0, B = I
      ts.position = ss.p;
      ts.velocity = J * dq;
      Eigen::Vector3d g;  // the barrier's gradient and Hessian at the point (radial or sigma form)
      Eigen::Matrix3d H;
      BarrierRow br = barrier_row(se, ts, 0.0, bof, &g, &H);
      ConstraintRows::Row a;
      accel_row_to_decision(br, J * ddq0 + point_bias_acceleration(fr, fv, cap.frame, ss.p, dq), J * Bq, a);
      if (sliding_ && ss.s > 0.0 && ss.s < 1.0) {  // sliding minimum
        const Eigen::Vector3d d = B - A;
        const double c = sliding_term(d.dot(H * d), d.dot(H * ts.velocity) + g.dot(w.cross(d)), ss.s,
                                      1.0 / (bo.alpha1 + bo.alpha2));
        br.psi2_free -= c;
        br.rhs += c;
      }
      if (!builder.was_built(id_offset + k) && have_prev_ && br.hd + bo.alpha1 * br.h < 0.0 && late_rows_++ == 0)
        first_late_ = cap.name + " / superellipsoids[" + std::to_string(i) + "]: psi1 = " +
                      format_double(br.hd + bo.alpha1 * br.h) + " when its row started";
      if (ss.sigma <= -1.0) continue;  // the radial form is undefined at the centre: no row (reported inside)
      rows.add(a, builder.rhs(id_offset + k, br.psi2_free, a), RowKind::body, k);
    }
  }
  have_prev_ = true;
}

BodyCheck WholeBodyRows::check(const FrankaFrames& fr, const std::vector<double>* floors) const {
  BodyCheck out;
  // Every pair's D_u first (cheap; append_rows reuses it), then the exact minimum: first the pair
  // of the smallest D_u, which usually holds the sample's minimum and so prunes the rest, then
  // the others in index order. The order changes only which pairs are evaluated (and so their
  // hints), not the minimum: a pair is skipped only when a lower bound of its sigma cannot lower
  // the sample's minimum or its capsule's.
  const int nc = static_cast<int>(caps_.size());
  du_.resize(grown_.size());
  lb_.resize(grown_.size());
  du_valid_ = true;
  int first = 0;
  for (int c = 0; c < nc; ++c) {
    const BodyCapsule& cap = caps_[c];
    ends_[2 * c] = fr.point(cap.frame, cap.a);
    ends_[2 * c + 1] = fr.point(cap.frame, cap.b);
    for (int i = 0; i < nse_; ++i) {
      const int k = c * nse_ + i;
      du_[k] = scaled_segment_distance(grown_[k], ends_[2 * c], ends_[2 * c + 1]);
      lb_[k] = gauge_distance_lower_bound(du_[k], gauge_factor_[k], s_min_[k]);
      if (du_[k] < du_[first]) first = k;
    }
  }
  std::fill(checked_.begin(), checked_.end(), 0);
  const int np = static_cast<int>(grown_.size());
  for (int j = -1; j < np; ++j) {
    const int k = j < 0 ? first : j;
    if (j == first) continue;
    const int c = k / nse_, i = k % nse_;
    // Skipped: outside for sure, and unable to lower the sample's minimum or the capsule's
    // (the run's so far, when given; else the sample's).
    const double cap_floor = floors && static_cast<int>(floors->size()) == nc
                                 ? std::min((*floors)[c], out.capsule_min[c]) : out.capsule_min[c];
    const auto cannot_lower = [&](double lb) { return lb > 0.0 && lb >= out.h_min && lb >= cap_floor; };
    // The bound of sigma_lower_bound_at_scaled_distance without its power first: for D_u^2 >= 3
    // and n >= 1, 3 (D_u^2 / 3)^n >= D_u^2, so the bound is at least D_u^2 - 1 (shaved alike).
    const double du2 = du_[k] * du_[k];
    if (du2 >= 3.0 && cannot_lower((du2 - 1.0) - 1e-12 * du2)) continue;
    if (cannot_lower(sigma_lower_bound_at_scaled_distance(du_[k], grown_[k].exponent))) continue;
    const SuperEllipsoid& se = grown_[k];
    const SegmentSigma ss = segment_min_sigma(se, ends_[2 * c], ends_[2 * c + 1], 1e-10, hint_[k]);
    hint_[k] = ss.s;
    checked_[k] = 1;
    check_ss_[k] = ss;
    check_a_[k] = ends_[2 * c];
    check_b_[k] = ends_[2 * c + 1];
    const bool capsule_deepest = ss.sigma < out.capsule_min[c];
    out.capsule_min[c] = std::min(out.capsule_min[c], ss.sigma);
    // (g - 1) s_min at the axis's smallest gauge, shaved for rounding as the gauge bound is
    lb_[k] = std::max(lb_[k], sigma_distance_lower_bound(ss.sigma, se.exponent, s_min_[k]));
    if (ss.sigma < out.h_min || (ss.sigma == out.h_min && k < out.capsule * nse_ + out.superellipsoid)) {
      out.h_min = ss.sigma;
      out.capsule = c;
      out.superellipsoid = i;
      out.point = ss.p;
    }
    const bool inside = ss.sigma < 0.0 && ss.sigma < -sigma_tolerance(se, ss.p);
    if (inside && (!out.inside || ss.sigma < out.inside_sigma ||
                   (ss.sigma == out.inside_sigma && k < out.inside_capsule * nse_ + out.inside_superellipsoid))) {
      out.inside = true;
      out.inside_capsule = c;
      out.inside_superellipsoid = i;
      out.inside_sigma = ss.sigma;
    }
    if (inside) out.capsule_inside[c] = true;
    if (inside && (capsule_deepest || out.capsule_inside_superellipsoid[c] < 0)) out.capsule_inside_superellipsoid[c] = i;
  }
  for (int k = 0; k < np; ++k) {
    const int c = k / nse_;
    out.capsule_clearance[c] = std::min(out.capsule_clearance[c], lb_[k]);
  }
  return out;
}

}  // namespace fg

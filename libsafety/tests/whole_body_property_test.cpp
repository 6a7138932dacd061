// Whole-body safety and executability as a property, on the simulated Franka: seeded random
// scenes of thin plates in the workspace with references crossing them, of three kinds -
// through a vertical plate, under a horizontal plate (the tip passes below it but the shaft
// above the tip would cut it), and through the gap between two plates. Every run is checked
// from its written columns only, by code of this file (independent of the filter's):
//  - forward kinematics from q by the Craig DH table (panda.md 1), the capsules restated from
//    franka_arm.xacro (franka_bodies.hpp): no capsule axis point (every 2 mm) inside a plate,
//    and every point of a fine grid on each plate's surface (41 x 96, parametric) at least the
//    capsule radius from the axis segment;
//  - the limits of panda.md 3 by finite differences of q, dq, tau at 1 kHz (rest before t0,
//    holding g(q0); the last row repeats the torque before it);
//  - the goal: reached within the tolerance, or the report says task_done false.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "formats/error.hpp"
#include "safety/filter.hpp"
#include "safety/franka_robot.hpp"
#include "safety/metrics.hpp"

namespace {

using Vec3 = Eigen::Vector3d;

struct Plate {
  Vec3 c;
  Eigen::Matrix3d R;  // columns = axes
  Vec3 s;
  double n;
  double sigma(const Vec3& p) const {
    const Vec3 q = R.transpose() * (p - c);
    double l = 0.0;
    for (int i = 0; i < 3; ++i) l += std::pow(std::abs(q[i] / s[i]), 2.0 * n);
    return l - 1.0;
  }
  fg::SuperEllipsoid se() const {
    fg::SuperEllipsoid e;
    e.center = c;
    e.rotation = R;
    e.semi_axes = s;
    e.exponent = n;
    return e;
  }
};

// Craig DH (panda.md 1): T = RotX(alpha) TransX(a) RotZ(q) TransZ(d); frames 1..7, 8 = flange.
std::array<Eigen::Isometry3d, 9> fk(const Eigen::Matrix<double, 7, 1>& q) {
  const double a[8] = {0, 0, 0, 0.0825, -0.0825, 0, 0.088, 0}, d[8] = {0.333, 0, 0.316, 0, 0.384, 0, 0, 0.107};
  const double al[8] = {0, -M_PI / 2, M_PI / 2, M_PI / 2, -M_PI / 2, M_PI / 2, M_PI / 2, 0};
  std::array<Eigen::Isometry3d, 9> T;
  T[0].setIdentity();
  for (int i = 0; i < 8; ++i) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.rotate(Eigen::AngleAxisd(al[i], Vec3::UnitX()));
    t.translate(Vec3(a[i], 0, 0));
    t.rotate(Eigen::AngleAxisd(i < 7 ? q[i] : 0.0, Vec3::UnitZ()));
    t.translate(Vec3(0, 0, d[i]));
    T[i + 1] = T[i] * t;
  }
  return T;
}

struct Cap {
  int frame;
  Vec3 a, b;
  double r;
};

std::vector<Cap> capsules(double tool_length, double tool_radius) {
  const double h = std::sqrt(0.5);
  auto z = [](int f, double cz, double l, double r, double cy = 0) {
    return Cap{f, Vec3(0, cy, cz - l / 2), Vec3(0, cy, cz + l / 2), r};
  };
  return {Cap{8, Vec3::Zero(), Vec3(0, 0, tool_length), tool_radius},
          z(7, 0.01, 0.14, 0.04),
          Cap{7, Vec3(0.06 * h, 0.06 * h, 0.082) - 0.005 * Vec3(h, h, 0), Vec3(0.06 * h, 0.06 * h, 0.082) + 0.005 * Vec3(h, h, 0), 0.03},
          z(6, -0.03, 0.08, 0.05),
          z(5, -0.26, 0.10, 0.06),
          z(5, -0.13, 0.14, 0.025, 0.08),
          z(4, 0.0, 0.12, 0.06)};
}

// Points on the plate's surface (the parametric form of sigma = 0: q1 = s1 c(eta) c(omega),
// q2 = s2 c(eta) s(omega), q3 = s3 s(eta) with c(x) = sgn(cos x) |cos x|^(1/n), s likewise).
std::vector<Vec3> surface_points(const Plate& p) {
  std::vector<Vec3> out;
  auto pw = [&](double x) { return (x < 0 ? -1.0 : 1.0) * std::pow(std::abs(x), 1.0 / p.n); };
  const int ne = 40, no = 96;
  for (int i = 0; i <= ne; ++i) {
    const double eta = -M_PI / 2 + M_PI * i / ne;
    for (int j = 0; j < no; ++j) {
      const double om = 2 * M_PI * j / no;
      const Vec3 q(p.s[0] * pw(std::cos(eta)) * pw(std::cos(om)), p.s[1] * pw(std::cos(eta)) * pw(std::sin(om)),
                   p.s[2] * pw(std::sin(eta)));
      out.push_back(p.c + p.R * q);
    }
  }
  return out;
}

double segment_distance(const Vec3& x, const Vec3& A, const Vec3& B) {
  const Vec3 d = B - A;
  const double t = std::clamp((x - A).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (A + t * d - x).norm();
}

// Clearance of the capsule from the plates: min over surface points of (distance to the axis
// segment - radius), and -1 when an axis point (every 2 mm) is inside a plate. Plates far from
// the capsule (bounding spheres apart) are skipped.
// A plate's surface points in patches of 16 neighbours (along omega), each with a bounding
// sphere: every point x of a patch has |x - centre| <= radius, so its distance to a segment is
// at least the centre's less the radius, and a patch that cannot go below a given floor is
// skipped without changing any minimum at or under that floor.
struct Patch {
  Vec3 centre;
  double radius = 0.0;
  std::vector<Vec3> pts;
};

std::vector<Patch> patches(const std::vector<Vec3>& pts) {
  std::vector<Patch> out;
  for (std::size_t i = 0; i < pts.size(); i += 16) {
    Patch p;
    p.pts.assign(pts.begin() + static_cast<std::ptrdiff_t>(i), pts.begin() + static_cast<std::ptrdiff_t>(std::min(pts.size(), i + 16)));
    p.centre = Vec3::Zero();
    for (const Vec3& x : p.pts) p.centre += x;
    p.centre /= static_cast<double>(p.pts.size());
    for (const Vec3& x : p.pts) p.radius = std::max(p.radius, (x - p.centre).norm());
    out.push_back(std::move(p));
  }
  return out;
}

// The capsule's clearance to the plates (m; -1 when its axis enters one), exact whenever it is
// below `floor` (the run's smallest so far); above it, only "at least floor" is known, which is
// all a run-wise minimum needs.
double capsule_clearance(const Cap& c, const Eigen::Isometry3d& T, const std::vector<Plate>& plates,
                         const std::vector<std::vector<Patch>>& surf, double floor) {
  const Vec3 A = T * c.a, B = T * c.b;
  double m = 1e300;
  const int n = std::max(2, static_cast<int>(std::ceil((B - A).norm() / 0.002)) + 1);
  for (std::size_t k = 0; k < plates.size(); ++k) {
    const Plate& p = plates[k];
    if (((A + B) / 2 - p.c).norm() > (B - A).norm() / 2 + c.r + p.s.norm() + 0.01) continue;
    for (int i = 0; i < n; ++i)
      if (p.sigma(A + (B - A) * (static_cast<double>(i) / (n - 1))) < 0.0) return -1.0;
    for (const Patch& q : surf[k]) {
      if (segment_distance(q.centre, A, B) - q.radius - c.r >= std::min(m, floor)) continue;
      for (const Vec3& x : q.pts) m = std::min(m, segment_distance(x, A, B) - c.r);
    }
  }
  return m;
}

Eigen::Matrix3d frame_with_normal(const Vec3& nrm, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(0, 2 * M_PI);
  const Vec3 z = nrm.normalized();
  Vec3 x = (std::abs(z.z()) < 0.9 ? Vec3::UnitZ() : Vec3::UnitX()).cross(z).normalized();
  x = Eigen::AngleAxisd(U(rng) * 0.05, z) * x;  // small in-plane turn
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;  // thin axis = normal
  return R;
}

struct Scene {
  std::vector<Plate> plates;
  fg::Reference ref;
  int kind = 0;
};

// A min-jerk straight reference from p0 to p1 over T seconds at 100 Hz, with velocities.
fg::Reference min_jerk(const Vec3& p0, const Vec3& p1, double T) {
  fg::Reference r;
  r.has_velocity = true;
  for (int k = 0; k <= static_cast<int>(std::round(T * 100)); ++k) {
    const double t = k / 100.0, u = t / T;
    const double s = u * u * u * (10 - 15 * u + 6 * u * u), ds = 30 * u * u * (1 - u) * (1 - u) / T;
    const Vec3 p = p0 + s * (p1 - p0), v = ds * (p1 - p0);
    r.t.push_back(t);
    r.x.push_back(p.x());
    r.y.push_back(p.y());
    r.z.push_back(p.z());
    r.vx.push_back(v.x());
    r.vy.push_back(v.y());
    r.vz.push_back(v.z());
  }
  return r;
}

Scene make_scene(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  auto u = [&](double a, double b) { return a + (b - a) * U(rng); };
  Scene sc;
  sc.kind = static_cast<int>(seed % 3);
  const Vec3 c(u(0.45, 0.6), u(-0.15, 0.15), u(0.24, 0.34));
  const double n = u(2.0, 4.0), len = u(0.16, 0.26), T = len / u(0.08, 0.15) * 1.875;  // peak speed 1.875x mean
  const Vec3 side = U(rng) < 0.5 ? Vec3::UnitX() : Vec3::UnitY();
  if (sc.kind == 0) {  // through a vertical plate, normal along x or y
    sc.plates.push_back({c, frame_with_normal(side, rng), Vec3(u(0.03, 0.06), u(0.03, 0.06), u(0.002, 0.005)), n});
    const Vec3 off = sc.plates[0].R.col(0) * u(-0.02, 0.02) + sc.plates[0].R.col(1) * u(-0.02, 0.02);
    sc.ref = min_jerk(c + off - side * len / 2, c + off + side * len / 2, T);
  } else if (sc.kind == 1) {  // under a horizontal plate: the shaft would cut it
    sc.plates.push_back({c, frame_with_normal(Vec3::UnitZ(), rng), Vec3(u(0.03, 0.05), u(0.03, 0.05), u(0.002, 0.004)), n});
    const Vec3 below = c - Vec3(0, 0, u(0.03, 0.06));
    sc.ref = min_jerk(below - side * len / 2, below + side * len / 2, T);
  } else {  // through the gap between two vertical plates (normals along `other`)
    const Vec3 other = side.x() > 0 ? Vec3::UnitY() : Vec3::UnitX();
    const double gap = u(0.03, 0.06), t = u(0.002, 0.004), w = u(0.03, 0.05);
    for (int sgn : {-1, 1})
      sc.plates.push_back({c + sgn * other * (gap / 2 + t), frame_with_normal(other, rng), Vec3(w, u(0.03, 0.05), t), n});
    sc.ref = min_jerk(c - side * len / 2, c + side * len / 2, T);
  }
  return sc;
}

// A cascade of 2-4 parallel vertical plates (normal along `side`), gaps 0.04-0.1 m, staggered
// sideways, and a reference crossing all of them (the paper's simulation 2 in miniature).
Scene make_cascade(std::uint64_t seed) {
  std::mt19937_64 rng(seed * 7919 + 17);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  auto u = [&](double a, double b) { return a + (b - a) * U(rng); };
  Scene sc;
  sc.kind = 3;
  const Vec3 side = U(rng) < 0.5 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 across = side.x() > 0 ? Vec3::UnitY() : Vec3::UnitX();
  const int count = 2 + static_cast<int>(U(rng) * 3);
  const double n = u(2.0, 4.0);
  Vec3 c(u(0.45, 0.55), u(-0.1, 0.1), u(0.24, 0.32));
  c -= side * 0.05 * (count - 1);
  double along = 0.0;
  for (int i = 0; i < count; ++i) {
    const Vec3 ci = c + side * along + across * u(-0.03, 0.03);
    sc.plates.push_back({ci, frame_with_normal(side, rng), Vec3(u(0.03, 0.06), u(0.03, 0.06), u(0.002, 0.004)), n});
    along += u(0.04, 0.1);
  }
  along -= 0.0;
  const double len = along + u(0.1, 0.16), speed = u(0.06, 0.12);
  const Vec3 mid = c + side * (sc.plates.size() > 1 ? (sc.plates.back().c - c).dot(side) / 2 : 0.0);
  const Vec3 a = mid - side * len / 2 + across * u(-0.01, 0.01), b = mid + side * len / 2 + across * u(-0.01, 0.01);
  sc.ref = min_jerk(a, b, len / speed * 1.875);
  return sc;
}

struct Outcome {
  bool ran = false;
  double body_min = 1e300;  // independent clearance (m): min distance to the plates minus the radius
  double worst_ratio = 0.0;
  const char* worst_what = "";
  bool goal_reached = false, report_task_done = false, report_ok = false;
  long infeasible = 0;
  std::string first_infeasible;  // the filter's reason for the first infeasible step
  double detour = 0.0, extra_path = 0.0;  // from the written p and p_ref columns
  long reversals = 0;
};

void check_limits(const fg::FilterResult& r, const fg::FrankaModel& m, Outcome& o) {
  const double jerk[7] = {7500, 3750, 5000, 6250, 7500, 10000, 10000};  // panda.md 3
  const std::size_t n = r.samples.size();
  const double dt = 1e-3;
  Eigen::Matrix<double, 7, 1> ddq_prev = Eigen::Matrix<double, 7, 1>::Zero();
  auto bump = [&](double ratio, const char* what) {
    if (ratio > o.worst_ratio) {
      o.worst_ratio = ratio;
      o.worst_what = what;
    }
  };
  for (std::size_t k = 0; k < n; ++k) {
    const auto& s = r.samples[k];
    for (int i = 0; i < 7; ++i) {
      bump((s.q[i] - m.q_min[i]) < 0 ? 2.0 : 0.0, "q_min");
      bump((m.q_max[i] - s.q[i]) < 0 ? 2.0 : 0.0, "q_max");
      bump(std::abs(s.dq[i]) / m.dq_max[i], "dq");
      bump(std::abs(s.tau[i]) / m.tau_max[i], "tau");
      if (k + 1 < n) {
        const double prev = k == 0 ? r.tau_before[i] : r.samples[k - 1].tau[i];
        bump(std::abs(s.tau[i] - prev) / dt / 1000.0, "dtau");
      }
      if (k + 1 < n) {
        const auto& nx = r.samples[k + 1];
        bump(std::abs(nx.q[i] - s.q[i]) / dt / m.dq_max[i], "dq (fd)");
        const double ddq = (nx.dq[i] - s.dq[i]) / dt;
        bump(std::abs(ddq) / m.ddq_max[i], "ddq");
        bump(std::abs(ddq - ddq_prev[i]) / dt / jerk[i], "jerk");
        ddq_prev[i] = ddq;
      }
    }
  }
}

Outcome run_scene(const Scene& sc, fg::FilterMethod method, fg::GuidanceMode guidance = fg::GuidanceMode::plan,
                  fg::Tracking tracking = fg::Tracking::paper) {
  Outcome o;
  fg::FrankaRobotOptions ro;
  ro.gain_ramp_time = 0.5;  // as fg-filter
  fg::FrankaRobot robot(ro);
  fg::FilterOptions opt;
  opt.method = method;
  opt.guidance_mode = guidance;
  opt.tracking = tracking;
  opt.check_substeps = 4;
  std::vector<fg::SuperEllipsoid> env;
  for (const Plate& p : sc.plates) env.push_back(p.se());
  fg::FilterResult r;
  try {
    r = fg::run_filter(env, sc.ref, "scene", robot, opt);
  } catch (const fg::InputError&) {
    return o;  // invalid scene (a start inside a grown plate, unreachable): not run
  }
  o.ran = true;
  const auto caps = capsules(0.10, 0.004);
  std::vector<std::vector<Patch>> surf;
  for (const Plate& p : sc.plates) surf.push_back(patches(surface_points(p)));
  for (const auto& s : r.samples) {
    const auto T = fk(s.q);
    for (const Cap& c : caps)
      o.body_min = std::min(o.body_min, capsule_clearance(c, T[c.frame], sc.plates, surf, o.body_min));
  }
  check_limits(r, robot.model(), o);
  const Vec3 goal(sc.ref.x.back(), sc.ref.y.back(), sc.ref.z.back());
  o.goal_reached = (r.samples.back().p - goal).norm() <= opt.goal_tolerance;
  const fg::Metrics m = fg::compute_metrics(r, opt.goal_tolerance);
  o.report_task_done = m.task_done;
  o.report_ok = m.collision_free && m.within_limits;
  o.infeasible = r.infeasible_steps;
  if (!r.infeasible_reasons.empty()) o.first_infeasible = r.infeasible_reasons.front();
  double path = 0.0, rpath = 0.0;
  for (std::size_t k = 0; k < r.samples.size(); ++k) {
    o.detour = std::max(o.detour, (r.samples[k].p - r.samples[k].p_ref).norm());
    if (k > 0) {
      path += (r.samples[k].p - r.samples[k - 1].p).norm();
      rpath += (r.samples[k].p_ref - r.samples[k - 1].p_ref).norm();
    }
  }
  o.extra_path = path - rpath;
  o.reversals = m.lateral_reversals;
  return o;
}

void run_many(int count, std::uint64_t base, fg::Tracking tracking = fg::Tracking::paper) {
  int ran = 0, inside = 0, over = 0, done = 0, kinds[3] = {0, 0, 0}, infeasible_runs = 0, mismatch = 0;
  double worst_body = 1e300, worst_ratio = 0.0;
  for (int i = 0; i < count; ++i) {
    const Scene sc = make_scene(base + static_cast<std::uint64_t>(i));
    const Outcome o =
        run_scene(sc, i % 2 ? fg::FilterMethod::hocbf : fg::FilterMethod::fg_hocbf, fg::GuidanceMode::plan, tracking);
    if (!o.ran) continue;
    ++ran;
    ++kinds[sc.kind];
    worst_body = std::min(worst_body, o.body_min);
    worst_ratio = std::max(worst_ratio, o.worst_ratio);
    if (o.infeasible > 0) ++infeasible_runs;
    if (o.body_min < 0.0) {
      ++inside;
      ADD_FAILURE() << "scene " << i << " (kind " << sc.kind << "): a body part inside a plate, sigma " << o.body_min
                    << ", infeasible steps " << o.infeasible;
    }
    if (o.worst_ratio > 1.0) {
      ++over;
      ADD_FAILURE() << "scene " << i << " (kind " << sc.kind << "): " << o.worst_what << " at " << o.worst_ratio
                    << " x its limit, infeasible steps " << o.infeasible;
    }
    if (o.goal_reached) ++done;
    if (o.goal_reached != o.report_task_done) ++mismatch;
    EXPECT_EQ(o.goal_reached, o.report_task_done) << "scene " << i;
    if (o.body_min >= 0.0 && o.worst_ratio <= 1.0) {
      EXPECT_TRUE(o.report_ok) << "scene " << i << ": the report flags a run the independent check finds clean";
    }
    if (o.infeasible == 0 && !o.report_ok) {  // what is checked is what is enforced
      ++mismatch;
      ADD_FAILURE() << "scene " << i << ": the QP was feasible at every step and the verdict is unsafe";
    }
  }
  std::printf(
      "whole body: %d scenes run of %d (kinds %d/%d/%d), body inside %d, limit violations %d, worst independent "
      "clearance %.4g m, worst limit ratio %.4f, goal reached %d, runs with infeasible steps %d, verdict mismatches %d\n",
      ran, count, kinds[0], kinds[1], kinds[2], inside, over, worst_body, worst_ratio, done, infeasible_runs, mismatch);
  EXPECT_GE(ran, count * 8 / 10);
}

TEST(WholeBodyProperty, FrankaPlates100) { run_many(100, 1000); }

// The same checks and scenes with --tracking decoupled (FrankaRobot::decoupled_command).
TEST(WholeBodyProperty, FrankaPlates100DecoupledTracking) { run_many(100, 1000, fg::Tracking::decoupled); }
// 100 other scenes, both trackings side by side (--gtest_also_run_disabled_tests).
TEST(WholeBodyProperty, DISABLED_FrankaPlates100OtherScenesBothTrackings) {
  run_many(100, 4000, fg::Tracking::paper);
  run_many(100, 4000, fg::Tracking::decoupled);
}

// The full 300 (the first 100 are the test above): ctest -L long (with -DFG_LONG_TESTS=ON), or
// --gtest_also_run_disabled_tests.
TEST(WholeBodyProperty, DISABLED_FrankaPlates300) { run_many(300, 1000); }

// The samples' verification on its own thread (FilterOptions::verify_thread, the default) gives
// the inline verification's bits: every written column (h_min, h_body_min, the body index, q, dq,
// tau, ...) and the report's figures (per-body minima and inside counts, the limit ratios), on
// Franka scenes of every kind, three-plate cascades among them, with hocbf (whose shaft may enter:
// the inside counts are compared too) and fg-hocbf. Fails on a chain shared between the two
// threads (KDL's Joint::pose caches its last pose), which changed the threaded check's minima.
TEST(WholeBodyProperty, VerifierThreadGivesTheInlineBits) {
  int compared = 0, with_inside = 0;
  for (std::uint64_t seed = 1000; seed < 1009; ++seed) {
    const Scene sc = seed < 1006 ? make_scene(seed) : make_cascade(seed);
    for (auto method : {fg::FilterMethod::hocbf, fg::FilterMethod::fg_hocbf}) {
      std::vector<fg::SuperEllipsoid> env;
      for (const Plate& p : sc.plates) env.push_back(p.se());
      fg::FilterResult r[2];
      bool ran = true;
      for (int threaded = 0; threaded < 2 && ran; ++threaded) {
        fg::FrankaRobotOptions ro;
        ro.gain_ramp_time = 0.5;
        fg::FrankaRobot robot(ro);
        fg::FilterOptions opt;
        opt.method = method;
        opt.check_substeps = 4;
        opt.verify_thread = threaded == 1;
        try {
          r[threaded] = fg::run_filter(env, sc.ref, "scene", robot, opt);
        } catch (const fg::InputError&) {
          ran = false;
        }
      }
      if (!ran) continue;
      ++compared;
      const fg::Table a = fg::filter_table(r[0]), b = fg::filter_table(r[1]);
      ASSERT_EQ(a.columns, b.columns);
      ASSERT_EQ(a.rows.size(), b.rows.size());
      for (std::size_t k = 0; k < a.rows.size(); ++k) ASSERT_EQ(a.rows[k], b.rows[k]) << "seed " << seed << " row " << k;
      EXPECT_EQ(r[0].body_min, r[1].body_min);
      EXPECT_EQ(r[0].body_inside_samples, r[1].body_inside_samples);
      EXPECT_EQ(r[0].body_first_inside_t, r[1].body_first_inside_t);
      const fg::FilterOptions opt;
      EXPECT_EQ(fg::metrics_json(fg::compute_metrics(r[0]), r[0], opt).dump(),
                fg::metrics_json(fg::compute_metrics(r[1]), r[1], opt).dump());
      for (long c : r[0].body_inside_samples) with_inside += c > 0;
      EXPECT_GT(r[1].verify_cpu_seconds, 0.0);
    }
  }
  EXPECT_GE(compared, 12);
  std::printf("compared %d runs, %d body parts inside somewhere\n", compared, with_inside);
}

// FG-HOCBF (planned guidance, the default) against plain HOCBF on the same scenes -
// the property generator's scenes and multi-plate cascades (gaps 0.04-0.1 m) - every run
// checked as above (bodies by FK from q, limits by finite differences). Detour = max |p - p_ref|
// from the written columns. Required: FG-HOCBF's mean and p90 detour each <= 0.8 x HOCBF's,
// the goal reached at least as often, 0 body or limit violations for FG-HOCBF, and any of
// HOCBF's flagged by its own report. The paper's guidance
// and APF run too when FG_GUIDANCE_CSV names a file (per-scene rows for the histogram:
// scripts/guidance_histogram.py; make -f Makefile.examples guidance-comparison).
double p90(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[static_cast<std::size_t>(std::ceil(0.9 * v.size())) - 1];
}

void compare_guidance(int count, std::uint64_t base) {
  const char* csv_path = std::getenv("FG_GUIDANCE_CSV");
  std::FILE* csv = csv_path ? std::fopen(csv_path, "w") : nullptr;
  if (csv) std::fprintf(csv, "scene,kind,method,detour,extra_path,reversals,goal,body_min,worst_ratio\n");
  std::vector<double> dfg, dh;
  int goals_fg = 0, goals_h = 0, ran = 0, violations = 0, baseline_violations = 0;
  const char* only = std::getenv("FG_GUIDANCE_SCENE");  // one scene index, for a closer look
  for (int i = 0; i < count; ++i) {
    if (only && i != std::atoi(only)) continue;
    const std::uint64_t seed = base + static_cast<std::uint64_t>(i);
    const Scene sc = i % 10 < 7 ? make_scene(seed) : make_cascade(seed);
    const Outcome fg = run_scene(sc, fg::FilterMethod::fg_hocbf);
    const Outcome h = run_scene(sc, fg::FilterMethod::hocbf);
    if (!fg.ran || !h.ran) continue;
    ++ran;
    // FG-HOCBF: no violation at all. HOCBF (the baseline, stalling against the plates): a
    // violation must at least be flagged by its own report (the relaxed QP is never silent).
    for (const Outcome* o : {&fg, &h})
      if (o->body_min < 0.0 || o->worst_ratio > 1.0) {
        std::printf("scene %d kind %d %s: body %.3g, %s %.3g, infeasible steps %ld, the report's verdict %s\n", i,
                    sc.kind, o == &fg ? "fg-hocbf" : "hocbf", o->body_min, o->worst_what, o->worst_ratio,
                    o->infeasible, o->report_ok ? "clean" : "flags it");
        if (!o->first_infeasible.empty()) std::printf("  first infeasible step: %s\n", o->first_infeasible.c_str());
        if (o == &fg) {
          ++violations;
          ADD_FAILURE() << "scene " << i << ": fg-hocbf violation";
        } else {
          ++baseline_violations;
          EXPECT_FALSE(o->report_ok) << "scene " << i << ": hocbf's violation not flagged by its report";
        }
      }
    dfg.push_back(fg.detour);
    dh.push_back(h.detour);
    goals_fg += fg.goal_reached;
    goals_h += h.goal_reached;
    if (csv) {
      auto row = [&](const char* name, const Outcome& o) {
        std::fprintf(csv, "%d,%d,%s,%.6f,%.6f,%ld,%d,%.6f,%.4f\n", i, sc.kind, name, o.detour, o.extra_path,
                     o.reversals, o.goal_reached ? 1 : 0, o.body_min, o.worst_ratio);
      };
      row("fg-hocbf", fg);
      row("hocbf", h);
      row("fg-hocbf-paper", run_scene(sc, fg::FilterMethod::fg_hocbf, fg::GuidanceMode::paper));
      row("apf", run_scene(sc, fg::FilterMethod::apf));
    }
  }
  if (csv) std::fclose(csv);
  double mfg = 0.0, mh = 0.0;
  for (double d : dfg) mfg += d;
  for (double d : dh) mh += d;
  mfg /= std::max<std::size_t>(1, dfg.size());
  mh /= std::max<std::size_t>(1, dh.size());
  std::printf("guidance: %d scenes run of %d; detour mean fg-hocbf %.4f hocbf %.4f (ratio %.3f), p90 %.4f %.4f (ratio "
              "%.3f); goal reached %d vs %d; violations fg-hocbf %d, hocbf %d (flagged by its report)\n",
              ran, count, mfg, mh, mfg / mh, p90(dfg), p90(dh), p90(dfg) / p90(dh), goals_fg, goals_h, violations,
              baseline_violations);
  EXPECT_GE(ran, count * 8 / 10);
  EXPECT_LE(mfg, 0.8 * mh);
  EXPECT_LE(p90(dfg), 0.8 * p90(dh));
  EXPECT_GE(goals_fg, goals_h);
  EXPECT_EQ(violations, 0);
}

TEST(GuidanceComparison, Scenes30) { compare_guidance(30, 5000); }

// The full 300 (ctest -L long, with -DFG_LONG_TESTS=ON).
TEST(GuidanceComparison, DISABLED_Scenes300) { compare_guidance(300, 5000); }

}  // namespace

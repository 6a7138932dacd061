#include "sample_verifier.hpp"

#include <ctime>
#include <kdl/chain.hpp>

namespace fg {

namespace {
// The verdict's sets: every body's capsule as it is (its radius, no clearance), so that "inside"
// means the body may touch the envelope itself.
WholeBodyOptions surface_options(WholeBodyOptions o) {
  o.clearance = 0.0;
  return o;
}
}  // namespace

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

BodyVerifier::BodyVerifier(const std::vector<SuperEllipsoid>& envelope, const FrankaModel& model,
                           const FilterOptions& opt, double clearance)
    : model_(model), wb_(envelope, surface_options(opt.whole_body), clearance) {
  model_.chain = std::make_shared<const KDL::Chain>(*model.chain);
}

void BodyVerifier::check(FilterSample& s, FilterResult& res) {
  franka_frames(model_, Vector7d(s.q.head<7>()), frames_);
  const BodyCheck c = wb_.check(frames_, &res.body_min);
  const std::size_t n = wb_.capsules().size();
  if (res.body_min.size() != n) {
    res.body_min.assign(n, std::numeric_limits<double>::infinity());
    res.body_inside_samples.assign(n, 0);
    res.body_first_inside_t.assign(n, -1.0);
    res.body_clearance.assign(n, std::numeric_limits<double>::infinity());
  }
  for (std::size_t i = 0; i < n; ++i) {
    res.body_min[i] = std::min(res.body_min[i], c.capsule_min[i]);
    res.body_clearance[i] = std::min(res.body_clearance[i], c.capsule_clearance[i]);
    if (c.capsule_inside[i] && res.body_inside_samples[i]++ == 0) res.body_first_inside_t[i] = s.t;
  }
  s.h_body_min = c.h_min;
  s.body_argmin = c.capsule;
  s.body_inside = c.inside;
  s.body_inside_capsule = c.inside_capsule;
  s.body_inside_superellipsoid = c.inside_superellipsoid;
  s.body_inside_sigma = c.inside_sigma;
}

}  // namespace fg

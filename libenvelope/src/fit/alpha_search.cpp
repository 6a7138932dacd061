#include "envelope/fit/alpha_search.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <stdexcept>

#include "envelope/fit/thickness.hpp"

namespace fg {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Evaluator {
  const std::vector<Eigen::Vector3d>& P;
  const std::vector<Eigen::Vector3d>& N;
  const AlphaSearchOptions& opt;
  std::map<double, double> cache;
  std::vector<std::pair<double, double>> history;
  int budget;
  int done = 0;

  // The clustering of the best alpha so far (smallest volume, ties to the smallest alpha: the
  // rule of the final choice), and of every alpha evaluated, so that none is computed twice.
  double best_alpha = 0.0, best_volume = kInf;
  KMeansResult best_clustering;
  std::map<double, KMeansResult> clusterings;

  // The objective of one clustering: the proxy (fast objective with the optimal method) or the
  // full fit; +infinity when the clusters cannot be fitted (a degenerate cluster at this alpha).
  double volume(const std::vector<int>& labels, bool full, FitEnvelopeResult* keep = nullptr,
                const std::vector<KnownFit>* known = nullptr) const {
    FitEnvelopeOptions fo = opt.fit;
    fo.parallel = opt.parallel;
    fo.known = known;
    if (full && opt.rerank_thickness > 0.0) fo.fit.thickness = opt.rerank_thickness;
    try {
      FitEnvelopeResult f = !full && opt.objective == AlphaObjective::fast && fo.fit.method == FitMethod::optimal
                                ? fit_envelope_proxy(P, N, labels, fo, opt.proxy)
                                : fit_envelope(P, N, labels, fo);
      const double v = f.status == FitEnvelopeResult::Status::ok ? f.total_volume : kInf;
      if (keep) *keep = std::move(f);
      return v;
    } catch (const std::invalid_argument&) {
      return kInf;
    }
  }

  double single(double a, KMeansResult& km) const {
    KMeansOptions ko = opt.kmeans;
    ko.alpha = a;
    km = normal_kmeans(P, N, ko);
    return volume(km.labels, false);
  }

  // Evaluates the new alphas of `as` (concurrently), in budget; returns their volumes.
  std::vector<double> batch(std::vector<double> as) {
    for (double& a : as) a = std::clamp(a, 0.0, 1.0);
    std::vector<double> fresh;
    for (double a : as)
      if (!cache.count(a) && std::find(fresh.begin(), fresh.end(), a) == fresh.end() &&
          done + static_cast<int>(fresh.size()) < budget)
        fresh.push_back(a);
    std::vector<double> v(fresh.size());
    std::vector<KMeansResult> km(fresh.size());
    auto one = [&](std::size_t i) { v[i] = single(fresh[i], km[i]); };
    if (opt.parallel)
      tbb::parallel_for(std::size_t(0), fresh.size(), one);
    else
      for (std::size_t i = 0; i < fresh.size(); ++i) one(i);
    for (std::size_t i = 0; i < fresh.size(); ++i) {
      cache[fresh[i]] = v[i];
      if (v[i] < best_volume || (v[i] == best_volume && std::isfinite(v[i]) && fresh[i] < best_alpha))
        best_alpha = fresh[i], best_volume = v[i], best_clustering = km[i];
      clusterings[fresh[i]] = std::move(km[i]);
      history.emplace_back(fresh[i], v[i]);
      ++done;
      if (opt.progress) opt.progress(std::min(1.0, static_cast<double>(done) / budget));
    }
    std::vector<double> out;
    for (double a : as) out.push_back(cache.count(a) ? cache[a] : kInf);
    return out;
  }
  double one(double a) { return batch({a})[0]; }
};

void run_ga(Evaluator& ev, const AlphaSearchOptions& opt) {
  std::mt19937_64 rng(opt.seed);
  auto U = [&] { return uniform01(rng()); };
  const int P = std::max(2, opt.population);
  std::vector<double> pop(P);
  for (double& a : pop) a = U();
  std::vector<double> fit = ev.batch(pop);
  for (int g = 1; g < std::max(1, opt.generations); ++g) {
    const int best = static_cast<int>(std::min_element(fit.begin(), fit.end()) - fit.begin());
    std::vector<double> next{pop[best]};  // elitism
    auto pick = [&] {
      const int i = std::min(P - 1, static_cast<int>(U() * P)), j = std::min(P - 1, static_cast<int>(U() * P));
      return fit[i] <= fit[j] ? pop[i] : pop[j];
    };
    while (static_cast<int>(next.size()) < P) {
      const double x = pick(), y = pick();
      const double lo = std::min(x, y), hi = std::max(x, y), d = hi - lo;
      double c = lo - 0.5 * d + U() * 2.0 * d;  // BLX-0.5
      if (U() < 0.3) c += (U() * 2.0 - 1.0) * 0.15;
      next.push_back(std::clamp(c, 0.0, 1.0));
    }
    pop = next;
    fit = ev.batch(pop);
  }
}

void run_brent(Evaluator& ev, const AlphaSearchOptions& opt) {
  const int G = std::max(5, opt.evaluations / 2);
  std::vector<double> grid(G);
  for (int i = 0; i < G; ++i) grid[i] = static_cast<double>(i) / (G - 1);
  const std::vector<double> v = ev.batch(grid);
  const int bi = static_cast<int>(std::min_element(v.begin(), v.end()) - v.begin());
  double a = grid[std::max(0, bi - 1)], b = grid[std::min(G - 1, bi + 1)];
  // Brent's minimisation (golden section with parabolic steps) on [a, b].
  const double cg = 0.3819660112501051;
  double x = grid[bi], w = x, u = x, fx = v[bi], fw = fx, fv = fx, vv = x, d = 0.0, e = 0.0;
  while (ev.done < ev.budget) {
    const double xm = 0.5 * (a + b), tol = 1e-4 * std::abs(x) + 1e-6;
    if (std::abs(x - xm) <= 2.0 * tol - 0.5 * (b - a)) break;
    bool golden = true;
    if (std::abs(e) > tol && std::isfinite(fx) && std::isfinite(fw) && std::isfinite(fv)) {
      double r = (x - w) * (fx - fv), q = (x - vv) * (fx - fw), p = (x - vv) * q - (x - w) * r;
      q = 2.0 * (q - r);
      if (q > 0.0) p = -p;
      q = std::abs(q);
      const double etemp = e;
      e = d;
      if (!(std::abs(p) >= std::abs(0.5 * q * etemp) || p <= q * (a - x) || p >= q * (b - x))) {
        d = p / q;
        u = x + d;
        if (u - a < 2.0 * tol || b - u < 2.0 * tol) d = xm >= x ? tol : -tol;
        golden = false;
      }
    }
    if (golden) {
      e = (x >= xm ? a - x : b - x);
      d = cg * e;
    }
    u = std::abs(d) >= tol ? x + d : x + (d >= 0 ? tol : -tol);
    const double fu = ev.one(u);
    if (fu <= fx) {
      (u >= x ? a : b) = x;
      vv = w, fv = fw, w = x, fw = fx, x = u, fx = fu;
    } else {
      (u < x ? a : b) = u;
      if (fu <= fw || w == x) {
        vv = w, fv = fw, w = u, fw = fu;
      } else if (fu <= fv || vv == x || vv == w) {
        vv = u, fv = fu;
      }
    }
  }
}

}  // namespace

namespace {

// The re-ranking's candidates (alpha, k-means seed): the `rerank` alphas of smallest proxy
// volume and alpha 0 at the given seed, then alpha 0 at `restarts` further seeds, then (with
// restart_best) the alpha of smallest proxy volume at those seeds; in that order ties go to the
// earlier one.
std::vector<std::pair<double, std::uint64_t>> rerank_candidates(const Evaluator& ev, const AlphaSearchOptions& opt,
                                                                std::uint64_t seed) {
  std::vector<std::pair<double, double>> byv;  // (proxy volume, alpha), finite only
  for (const auto& [a, v] : ev.cache)
    if (std::isfinite(v)) byv.emplace_back(v, a);
  std::sort(byv.begin(), byv.end());
  std::vector<std::pair<double, std::uint64_t>> cand;
  for (std::size_t i = 0; i < byv.size() && static_cast<int>(cand.size()) < opt.rerank; ++i)
    cand.emplace_back(byv[i].second, seed);
  if (std::find(cand.begin(), cand.end(), std::make_pair(0.0, seed)) == cand.end()) cand.emplace_back(0.0, seed);
  std::sort(cand.begin(), cand.end());
  for (int k = 1; k <= opt.restarts; ++k) cand.emplace_back(0.0, seed + static_cast<std::uint64_t>(k));
  if (opt.restart_best && !byv.empty() && byv[0].second != 0.0)
    for (int k = 1; k <= opt.restarts; ++k) cand.emplace_back(byv[0].second, seed + static_cast<std::uint64_t>(k));
  return cand;
}

// Re-ranking (fast objective only): the `rerank` alphas of smallest proxy volume, alpha 0
// (Euclidean k-means, the baselines' clustering) and alpha 0 at `restarts` further k-means seeds
// fitted in full; the smallest full volume wins. The proxy ranks neighbouring alphas poorly
// (alpha_search.hpp); this makes the result never worse than alpha 0 under the full fit, and
// lets the fitted volume, not one k-means seed, choose among the seeds' clusterings.
void rerank(Evaluator& ev, const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
            const AlphaSearchOptions& opt, const AlphaSearchOptions& o2, AlphaSearchResult& r) {
  const std::uint64_t seed = o2.kmeans.seed;
  std::vector<std::pair<double, std::uint64_t>> cand = rerank_candidates(ev, opt, seed);
  std::vector<double> full(cand.size(), kInf);
  std::vector<KMeansResult> kms(cand.size());
  std::vector<FitEnvelopeResult> fits(cand.size());
  const auto run = [&](std::size_t n, const auto& f) {
    if (opt.parallel)
      tbb::parallel_for(std::size_t(0), n, f);
    else
      for (std::size_t i = 0; i < n; ++i) f(i);
  };
  run(cand.size(), [&](std::size_t i) {  // the proxy's winner keeps its clustering
    const auto known = ev.clusterings.find(cand[i].first);
    if (cand[i] == std::make_pair(r.alpha, seed)) {
      kms[i] = r.clustering;
    } else if (cand[i].second == seed && known != ev.clusterings.end()) {  // evaluated in the search
      kms[i] = known->second;
    } else {
      KMeansOptions ko = o2.kmeans;
      ko.alpha = cand[i].first, ko.seed = cand[i].second;
      kms[i] = normal_kmeans(points, normals, ko);
    }
  });
  // A clustering equal to an earlier candidate's is not fitted again: it has that volume.
  std::vector<std::size_t> same(cand.size());
  std::vector<std::size_t> fresh;
  for (std::size_t i = 0; i < cand.size(); ++i) {
    same[i] = i;
    for (std::size_t j = 0; j < i && same[i] == i; ++j)
      if (same[j] == j && kms[j].labels == kms[i].labels) same[i] = j;
    if (same[i] == i) fresh.push_back(i);
  }
  // One after the other (each fit's clusters in parallel), every fit given the clusters the
  // earlier ones fitted (fit_cache.hpp): a cluster that two alphas or seeds share is fitted once,
  // and the digest makes the taken shape the cold fit's to the bit.
  std::vector<KnownFit> known;
  for (const std::size_t i : fresh) {
    full[i] = ev.volume(kms[i].labels, true, &fits[i], &known);
    known.insert(known.end(), fits[i].fitted.begin(), fits[i].fitted.end());
  }
  std::size_t w = cand.size();
  for (std::size_t i = 0; i < cand.size(); ++i) {
    full[i] = full[same[i]];
    r.reranked.emplace_back(cand[i].first, full[i]);
    r.reranked_seeds.push_back(cand[i].second);
    if (full[i] < (w < cand.size() ? full[w] : kInf)) w = i;
  }
  r.refits = static_cast<int>(fresh.size());
  if (w < cand.size()) {
    const std::size_t src = same[w];
    r.alpha = cand[w].first, r.seed = cand[w].second, r.volume = full[w], r.clustering = std::move(kms[w]);
    r.volume_is_full = true;
    r.fit = std::move(fits[src]);
  }
}

}  // namespace

AlphaSearchResult search_alpha(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                               const AlphaSearchOptions& opt) {
  if (opt.evaluations < 1 || opt.population < 1 || opt.generations < 1)
    throw std::invalid_argument("search_alpha: evaluations, population and generations must be >= 1");
  {  // argument checks of normal_kmeans, once, with a valid alpha
    KMeansOptions ko = opt.kmeans;
    ko.alpha = 0.0;
    ko.max_iterations = 1;
    normal_kmeans(points, normals, ko);
  }
  const int budget = opt.method == AlphaSearchMethod::ga ? std::max(2, opt.population) * std::max(1, opt.generations)
                                                         : opt.evaluations;
  // The thickness is a property of the cloud, not of alpha: measure it once (fit_envelope's rule).
  AlphaSearchOptions o2 = opt;
  if (!(o2.fit.fit.thickness > 0.0)) {
    const ThicknessResult t = measure_thickness(points, normals);
    if (t.status == ThicknessResult::Status::ok) o2.fit.fit.thickness = t.thickness;
  }
  Evaluator ev{points, normals, o2, {}, {}, budget, 0, 0.0, kInf, {}, {}};
  if (opt.method == AlphaSearchMethod::ga)
    run_ga(ev, o2);
  else
    run_brent(ev, o2);
  AlphaSearchResult r;
  r.seed = opt.kmeans.seed;
  r.history = ev.history;
  r.evaluations = ev.done;
  double best = kInf;
  for (const auto& [a, v] : ev.cache)  // ordered by alpha: ties go to the smallest alpha
    if (v < best) best = v, r.alpha = a;
  if (!std::isfinite(best)) return r;
  r.status = AlphaSearchResult::Status::ok;
  r.volume = best;
  if (ev.best_alpha != r.alpha) throw std::logic_error("search_alpha: best clustering bookkeeping");
  r.clustering = std::move(ev.best_clustering);  // normal_kmeans at r.alpha (deterministic)
  if (opt.rerank > 0 && opt.objective == AlphaObjective::fast && opt.fit.fit.method == FitMethod::optimal)
    rerank(ev, points, normals, opt, o2, r);  // the re-ranking above
  if (opt.progress) opt.progress(1.0);
  return r;
}

}  // namespace fg

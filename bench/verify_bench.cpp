// Ray throughput of the verification scene: a 12-super-ellipsoid envelope
// plus a 101,568-triangle blade-like shell, exact user geometry vs the same envelope
// tessellated into triangles in Embree (level 3: 1280 triangles each; level 4: 5120).
//   FirstHitExact / FirstHitTriangles<L>: closest hit of mesh + envelope, rays/s
//   IntervalsExact: all inside intervals of the envelope along the ray (volume, free gap)
//   CostRatio<L>: time per ray exact / triangles, measured back to back (target <= 3)
//   VerifyRotor37: verify_envelope on testdata/rotor37_blade.stl with a 12-body cover (< 1 s)
// Run: build-verify/bin/verify_bench
#include <benchmark/benchmark.h>

#include <ctime>
#include <random>

#include "envelope/verify/embree_scene.hpp"
#include "envelope/verify/verify_envelope.hpp"

namespace {

// Closed box [lo, hi] with an m x m grid per face (12 m^2 triangles).
fg::TriangleMesh box_shell(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int m) {
  fg::TriangleMesh mesh;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const int base = int(mesh.vertices.size());
      for (int j = 0; j <= m; ++j)
        for (int i = 0; i <= m; ++i) {
          Eigen::Vector3d p;
          p[axis] = side ? hi[axis] : lo[axis];
          p[u] = lo[u] + (hi[u] - lo[u]) * i / m;
          p[v] = lo[v] + (hi[v] - lo[v]) * j / m;
          mesh.vertices.push_back(p);
        }
      for (int j = 0; j < m; ++j)
        for (int i = 0; i < m; ++i) {
          const int a = base + j * (m + 1) + i, b = a + 1, c = a + m + 2, d = a + m + 1;
          if (side) {
            mesh.triangles.emplace_back(a, b, c);
            mesh.triangles.emplace_back(a, c, d);
          } else {
            mesh.triangles.emplace_back(a, c, b);
            mesh.triangles.emplace_back(a, d, c);
          }
        }
    }
  return mesh;
}

// nx x ny x nz overlapping n = 2 bodies, each containing its sub-box (semi-axes 1.35 x half).
std::vector<fg::SuperEllipsoid> cover(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int nx, int ny, int nz) {
  std::vector<fg::SuperEllipsoid> env;
  const Eigen::Vector3d cell = (hi - lo).cwiseQuotient(Eigen::Vector3d(nx, ny, nz));
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) {
        fg::SuperEllipsoid s;
        s.center = lo + cell.cwiseProduct(Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5));
        s.semi_axes = 0.5 * 1.35 * cell;
        s.exponent = 2.0;
        env.push_back(s);
      }
  return env;
}

struct Fixture {
  Eigen::Vector3d lo{-0.05, -0.02, -0.003}, hi{0.05, 0.02, 0.003};
  fg::TriangleMesh mesh = box_shell(lo, hi, 92);
  std::vector<fg::SuperEllipsoid> env = cover(lo, hi, 6, 2, 1);
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> rays;
  Fixture() {
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    for (int k = 0; k < 8192; ++k) {
      const Eigen::Vector3d o = Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized() * 0.15;
      const Eigen::Vector3d t = 0.5 * (lo + hi) + 0.6 * (hi - lo).cwiseProduct(Eigen::Vector3d(U(rng), U(rng), U(rng)));
      rays.emplace_back(o, (t - o).normalized());
    }
  }
};
const Fixture& fixture() {
  static const Fixture f;
  return f;
}

double cast_all(const fg::RayScene& scene) {
  double sum = 0;
  for (const auto& [o, d] : fixture().rays) {
    const fg::SceneHit h = scene.first_hit(o, d, 0.0, 1.0);
    if (h.kind != fg::SceneHit::Kind::none) sum += h.t;
  }
  return sum;
}

void FirstHitExact(benchmark::State& st) {
  const Fixture& f = fixture();
  const fg::RayScene scene(&f.mesh, &f.env);
  for (auto _ : st) benchmark::DoNotOptimize(cast_all(scene));
  st.counters["rays/s"] = benchmark::Counter(double(st.iterations() * f.rays.size()), benchmark::Counter::kIsRate);
  st.counters["triangles"] = double(f.mesh.triangles.size());
}
BENCHMARK(FirstHitExact)->Unit(benchmark::kMillisecond);

void FirstHitTriangles(benchmark::State& st) {
  const Fixture& f = fixture();
  fg::RaySceneOptions o;
  o.envelope_as_triangles = true;
  o.tessellation_level = int(st.range(0));
  const fg::RayScene scene(&f.mesh, &f.env, o);
  for (auto _ : st) benchmark::DoNotOptimize(cast_all(scene));
  st.counters["rays/s"] = benchmark::Counter(double(st.iterations() * f.rays.size()), benchmark::Counter::kIsRate);
}
BENCHMARK(FirstHitTriangles)->Arg(3)->Arg(4)->Unit(benchmark::kMillisecond);

void IntervalsExact(benchmark::State& st) {
  const Fixture& f = fixture();
  const fg::RayScene scene(nullptr, &f.env);
  std::vector<fg::SceneInterval> iv;
  for (auto _ : st) {
    double sum = 0;
    for (const auto& [o, d] : f.rays) {
      scene.envelope_intervals(o, d, 0.0, 1.0, iv);
      sum += fg::union_length(iv, 0.0, 1.0);
    }
    benchmark::DoNotOptimize(sum);
  }
  st.counters["rays/s"] = benchmark::Counter(double(st.iterations() * f.rays.size()), benchmark::Counter::kIsRate);
}
BENCHMARK(IntervalsExact)->Unit(benchmark::kMillisecond);

void CostRatio(benchmark::State& st) {
  const Fixture& f = fixture();
  fg::RaySceneOptions o;
  o.envelope_as_triangles = true;
  o.tessellation_level = int(st.range(0));
  const fg::RayScene exact(&f.mesh, &f.env), tri(&f.mesh, &f.env, o);
  // Thread CPU time: the machine is shared, wall time is not this process's cost.
  auto cpu = [] {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
  };
  double te = 0, tt = 0;
  for (auto _ : st) {
    const double t0 = cpu();
    benchmark::DoNotOptimize(cast_all(exact));
    const double t1 = cpu();
    benchmark::DoNotOptimize(cast_all(tri));
    const double t2 = cpu();
    te += t1 - t0;
    tt += t2 - t1;
  }
  st.counters["exact/triangles"] = te / tt;
}
BENCHMARK(CostRatio)->Arg(3)->Arg(4)->Unit(benchmark::kMillisecond);

void VerifyRotor37(benchmark::State& st) {
  const fg::TriangleMesh mesh = fg::load_mesh(std::string(FG_SOURCE_DIR) + "/testdata/rotor37_blade.stl");
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (const auto& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const auto env = cover(lo, hi, 3, 2, 2);
  bool complete = false;
  for (auto _ : st) {
    const fg::VerifyResult r = fg::verify_envelope(mesh, env);
    complete = r.coverage.complete;
    benchmark::DoNotOptimize(r.coverage.covered_fraction);
  }
  st.counters["complete"] = complete ? 1 : 0;
  st.counters["triangles"] = double(mesh.triangles.size());
}
BENCHMARK(VerifyRotor37)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

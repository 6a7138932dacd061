// fg-sample's uniform sampler against CGAL::Polygon_mesh_processing::sample_triangle_mesh:
// 1,000,000 points on a ~100,000-triangle fg-scene blade, same mesh, same run; prints the
// ratio. A benchmark, not a test: nothing here passes or fails.
#include <CGAL/Polygon_mesh_processing/distance.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "envelope/core/blade_scene.hpp"
#include "envelope/core/mesh.hpp"
#include "envelope/sample/sample_mesh.hpp"

namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using CgalMesh = CGAL::Surface_mesh<Kernel::Point_3>;
constexpr std::size_t kPoints = 1'000'000;

const fg::TriangleMesh& blade() {
  static const fg::TriangleMesh m = [] {
    fg::BladeSceneOptions o;
    o.blade.chord_points = 250;
    o.blade.span_stations = 100;
    o.blade.twist_tip = 0.5;
    return fg::make_blade_scene(o);  // 100,996 triangles
  }();
  return m;
}

const CgalMesh& cgal_blade() {
  static const CgalMesh cm = [] {
    CgalMesh c;
    std::vector<CgalMesh::Vertex_index> v;
    for (const auto& p : blade().vertices) v.push_back(c.add_vertex({p.x(), p.y(), p.z()}));
    for (const auto& t : blade().triangles) c.add_face(v[t[0]], v[t[1]], v[t[2]]);
    return c;
  }();
  return cm;
}

void BM_fg_uniform(benchmark::State& state) {
  fg::SampleOptions opt;
  opt.mode = fg::SampleMode::uniform;
  opt.points = kPoints;
  opt.orient = state.range(0) != 0;  // 1: with topology + orient_outward, as fg-sample runs it
  for (auto _ : state) {
    fg::SampleResult r = fg::sample_mesh(blade(), opt);
    benchmark::DoNotOptimize(r.cloud.points.data());
  }
  state.counters["triangles"] = static_cast<double>(blade().num_triangles());
}
BENCHMARK(BM_fg_uniform)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

void BM_cgal_sample_triangle_mesh(benchmark::State& state) {
  namespace PMP = CGAL::Polygon_mesh_processing;
  for (auto _ : state) {
    std::vector<Kernel::Point_3> out;
    out.reserve(kPoints);
    PMP::sample_triangle_mesh(cgal_blade(), std::back_inserter(out),
                              CGAL::parameters::use_random_uniform_sampling(true)
                                  .number_of_points_on_faces(kPoints)
                                  .do_sample_vertices(false)
                                  .do_sample_edges(false)
                                  .random_seed(1));
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_cgal_sample_triangle_mesh)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

// Console output plus the times, to print the ratio at the end: the median when run with
// --benchmark_repetitions (use --benchmark_enable_random_interleaving=true so both sides see
// the same machine load), else the single result.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> ms;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs) {
      const std::string name = r.run_name.str();
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name == "median") ms[name] = r.GetAdjustedRealTime();
      else if (r.run_type == Run::RT_Iteration && r.repetitions <= 1) ms[name] = r.GetAdjustedRealTime();
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  blade();
  cgal_blade();
  std::printf("mesh: %zu triangles, %zu points per run\n", blade().num_triangles(), kPoints);
  RatioReporter rep;
  benchmark::RunSpecifiedBenchmarks(&rep);
  const double cgal = rep.ms["BM_cgal_sample_triangle_mesh/min_time:2.000/real_time"];
  for (const char* n : {"BM_fg_uniform/1/min_time:2.000/real_time", "BM_fg_uniform/0/min_time:2.000/real_time"}) {
    const auto it = rep.ms.find(n);
    if (it != rep.ms.end() && cgal > 0)
      std::printf("%s: %.1f ms, CGAL %.1f ms, CGAL/fg = %.2f (fg also writes normals)\n", n, it->second, cgal,
                  cgal / it->second);
  }
  benchmark::Shutdown();
}

// Pressure projection (MGPCG) cost: ms per projection of a random velocity field (random
// divergence), all-walls and periodic boxes, and the CG iteration count. Threads from
// OMP_NUM_THREADS.
#include <benchmark/benchmark.h>

#include <random>

#include "solver/pressure_projection.hpp"

namespace {

using namespace mpapic;

template <int Dim>
void bench_projection(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const bool periodic = state.range(1) != 0;
  ProjectionSetup<Dim> s;
  s.grid.n.fill(n);
  s.grid.h = 1.0 / n;
  s.grid.periodic.fill(periodic);
  // Two random fields in turn, so that the warm start never sees its own problem again.
  std::array<StaggeredField<Dim>, Dim> u0, u1, solid;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> uniform(-1, 1);
  for (int a = 0; a < Dim; ++a) {
    s.face_fraction[a] = StaggeredField<Dim>(s.grid, GridShape<Dim>::face_staggering(a), 1.0);
    u0[a] = StaggeredField<Dim>(s.grid, GridShape<Dim>::face_staggering(a));
    solid[a] = u1[a] = u0[a];
    for (std::size_t f = 0; f < u0[a].size(); ++f) {
      const auto i = GridShape<Dim>::unlinear(u0[a].dims, f);
      if (!periodic && (i[a] == 0 || i[a] == n)) s.face_fraction[a].data[f] = 0;
      u0[a].data[f] = uniform(rng);
      u1[a].data[f] = uniform(rng);
    }
  }
  PressureProjection<Dim> projection(s);
  int iterations = 0;
  long solves = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto u = solves++ % 2 == 0 ? u0 : u1;
    state.ResumeTiming();
    const ProjectionStats st = projection.project(u, solid, 1e-8, 200);
    iterations = st.iterations;
    benchmark::DoNotOptimize(u[0].data.data());
  }
  state.counters["cg_iterations"] = iterations;
  state.counters["levels"] = projection.multigrid_levels();
}

}  // namespace

BENCHMARK(bench_projection<2>)->ArgNames({"n", "periodic"})
    ->Args({128, 0})->Args({128, 1})->Args({256, 0})->Args({256, 1})->Args({512, 0})->Args({512, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(bench_projection<3>)->ArgNames({"n", "periodic"})->Args({64, 0})->Args({64, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();

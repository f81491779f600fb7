// Pressure projection (MGPCG) cost: ms per projection of a random velocity field (random
// divergence), all-walls and periodic boxes, and the CG iteration count. Threads from
// OMP_NUM_THREADS.
#include <benchmark/benchmark.h>

#include <cmath>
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

// Time stepping: the pressure changes slowly between steps, so the warm start from the
// previous phi pays. u_k = grad q_k with q_k a smooth field drifting by a few percent per
// step (all-walls box), plus a fixed random solenoidal part the projection must keep.
void bench_projection_time_coherent(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  ProjectionSetup<2> s;
  s.grid.n = {n, n};
  s.grid.h = 1.0 / n;
  std::array<StaggeredField<2>, 2> solid;
  for (int a = 0; a < 2; ++a) {
    s.face_fraction[a] = StaggeredField<2>(s.grid, GridShape<2>::face_staggering(a), 1.0);
    solid[a] = StaggeredField<2>(s.grid, GridShape<2>::face_staggering(a));
    for (std::size_t f = 0; f < solid[a].size(); ++f) {
      const auto i = GridShape<2>::unlinear(solid[a].dims, f);
      if (i[a] == 0 || i[a] == n) s.face_fraction[a].data[f] = 0;
    }
  }
  StaggeredField<2> psi(s.grid, GridShape<2>::node_staggering());
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> uniform(-1, 1);
  for (std::size_t l = 0; l < psi.size(); ++l) {
    const auto i = GridShape<2>::unlinear(psi.dims, l);
    if (i[0] > 0 && i[1] > 0 && i[0] < n && i[1] < n) psi.data[l] = uniform(rng) * s.grid.h;
  }
  auto field = [&](int k) {
    std::array<StaggeredField<2>, 2> u = solid;
    const double t = 0.05 * k;
    auto q = [&](double x, double y) {
      return std::cos(M_PI * x) * std::cos(M_PI * y) * (1 + 0.3 * std::sin(t)) +
             0.2 * std::sin(2 * M_PI * x + t) * std::sin(M_PI * y);
    };
    for (int a = 0; a < 2; ++a)
      for (std::size_t f = 0; f < u[a].size(); ++f) {
        auto i = GridShape<2>::unlinear(u[a].dims, f);
        if (i[a] == 0 || i[a] == n) continue;
        const auto x = s.grid.position(GridShape<2>::face_staggering(a), i);
        const double e = 0.5 * s.grid.h;
        const double grad = a == 0 ? (q(x[0] + e, x[1]) - q(x[0] - e, x[1])) / s.grid.h
                                   : (q(x[0], x[1] + e) - q(x[0], x[1] - e)) / s.grid.h;
        auto j = i;
        j[1 - a] += 1;
        u[a].data[f] = grad + (a == 0 ? 1.0 : -1.0) * (psi(j) - psi(i)) / s.grid.h;
      }
    return u;
  };
  std::vector<std::array<StaggeredField<2>, 2>> steps;
  for (int k = 0; k < 16; ++k) steps.push_back(field(k));
  PressureProjection<2> projection(s);
  long k = 0;
  double iterations = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto u = steps[k++ % steps.size()];
    state.ResumeTiming();
    iterations += projection.project(u, solid, 1e-8, 200).iterations;
    benchmark::DoNotOptimize(u[0].data.data());
  }
  state.counters["cg_iterations"] = iterations / static_cast<double>(k);
}

}  // namespace

BENCHMARK(bench_projection_time_coherent)->ArgName("n")->Arg(128)->Arg(256)->Arg(512)
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(bench_projection<2>)->ArgNames({"n", "periodic"})
    ->Args({128, 0})->Args({128, 1})->Args({256, 0})->Args({256, 1})->Args({512, 0})->Args({512, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(bench_projection<3>)->ArgNames({"n", "periodic"})->Args({64, 0})->Args({64, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();

// ms per solver step, and per phase, for taylor_green_2d at 128^2, 256^2, 512^2 and the 3D
// Taylor-Green vortex at 64^3, 4 particles per cell. Target for later tuning: at most
// 15 ms per step at 256^2 on 2 cores. Run: build/bench/bench_solver_step
// (OMP_NUM_THREADS sets the threads).
#include <benchmark/benchmark.h>

#include <string>

#include "data_formats/case_file.hpp"
#include "solver/simulation.hpp"

namespace {

template <int Dim>
void solver_step(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::string source = std::string(MPAPIC_SOURCE_DIR) + (Dim == 2 ? "/cases/taylor_green_2d.toml" : "/cases/taylor_green_3d.toml");
  const std::string cells = Dim == 2 ? "[" + std::to_string(n) + "," + std::to_string(n) + "]"
                                     : "[" + std::to_string(n) + "," + std::to_string(n) + "," + std::to_string(n) + "]";
  const mpapic::Case c = mpapic::load_case(source, {"domain.cells=" + cells, "apic.particles_per_cell=4", "time.end=100",
                                                    "time.output_interval=100"});
  mpapic::Simulation<Dim> sim(c);
  sim.advance(sim.choose_dt(c.time.end));  // warm start of the pressure solve
  const auto before = sim.phase_seconds();
  for (auto _ : state) sim.advance(sim.choose_dt(c.time.end));
  const auto after = sim.phase_seconds();
  for (int p = 0; p < static_cast<int>(mpapic::Phase::count); ++p)
    state.counters[std::string(mpapic::phase_names[p]) + "_ms"] =
        benchmark::Counter(1e3 * (after[p] - before[p]) / static_cast<double>(state.iterations()));
  state.counters["particles"] = static_cast<double>(sim.particles().size());
}

BENCHMARK(solver_step<2>)->Arg(128)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(solver_step<3>)->Arg(64)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace

BENCHMARK_MAIN();

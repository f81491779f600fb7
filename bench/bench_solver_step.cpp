// ms per solver step, and per phase, for the shipped Taylor-Green cases: taylor_green_2d at
// 128^2, 256^2, 512^2 (4 particles per cell) and taylor_green_3d at 64^3 and 128^3 (8 per
// cell; 128^3 runs 10 steps, 16.8 M particles). Time is wall time, CPU the process's CPU
// time (all threads); the counters give ms per step of each phase, the particle rate
// (particles times steps per wall second) and the peak resident set size so far.
// plain:1 rows run the same at nu_t = 0 (plain APIC, the baseline of every paired run,
// whose zero microrotation the transfers leave out: transfer_channels).
// Targets (issue 12): 256^2 <= 30 ms on 1 thread, <= 15 ms on 2; 64^3 <= 300 ms; 128^3
// within 8 GiB. Run: build/bench/bench_solver_step [--benchmark_filter=...]
// (OMP_NUM_THREADS sets the threads; bench/solver_throughput.sh prints a table).
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <string>
#include <vector>

#include "data_formats/case_file.hpp"
#include "solver/simulation.hpp"
#include "solver/thread_policy.hpp"

namespace {

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

template <int Dim>
void solver_step(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int per_cell = static_cast<int>(state.range(1));
  const bool plain = state.range(2) != 0;  // nu_t = 0: plain APIC, the paired runs' baseline
  const std::string source = std::string(MPAPIC_SOURCE_DIR) + (Dim == 2 ? "/cases/taylor_green_2d.toml" : "/cases/taylor_green_3d.toml");
  const std::string cells = Dim == 2 ? "[" + std::to_string(n) + "," + std::to_string(n) + "]"
                                     : "[" + std::to_string(n) + "," + std::to_string(n) + "," + std::to_string(n) + "]";
  std::vector<std::string> set = {"domain.cells=" + cells, "apic.particles_per_cell=" + std::to_string(per_cell),
                                  "time.end=100", "time.output_interval=100"};
  if (plain) set.push_back("micropolar.nu_t=0");
  const mpapic::Case c = mpapic::load_case(source, set);
  mpapic::Simulation<Dim> sim(c);
  sim.advance(sim.choose_dt(c.time.end));  // warm start of the pressure solve
  const auto before = sim.phase_seconds();
  for (auto _ : state) sim.advance(sim.choose_dt(c.time.end));
  const auto after = sim.phase_seconds();
  const double steps = static_cast<double>(state.iterations());
  for (int p = 0; p < static_cast<int>(mpapic::Phase::count); ++p)
    state.counters[std::string(mpapic::phase_names[p]) + "_ms"] = benchmark::Counter(1e3 * (after[p] - before[p]) / steps);
  state.counters["particles"] = static_cast<double>(sim.particles().size());
  state.counters["transfer_channels"] = sim.transfer_channels();
  state.counters["particle_rate"] =
      benchmark::Counter(static_cast<double>(sim.particles().size()) * steps, benchmark::Counter::kIsRate);
  state.counters["peak_rss_MiB"] = peak_rss_mib();
}

BENCHMARK(solver_step<2>)
    ->ArgNames({"n", "ppc", "plain"})
    ->Args({128, 4, 0})
    ->Args({256, 4, 0})
    ->Args({512, 4, 0})
    ->Args({256, 4, 1})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0)
    ->UseRealTime()
    ->MeasureProcessCPUTime();
BENCHMARK(solver_step<3>)
    ->ArgNames({"n", "ppc", "plain"})
    ->Args({64, 8, 0})
    ->Args({64, 8, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5)
    ->UseRealTime()
    ->MeasureProcessCPUTime();
// Last, as peak_rss_MiB is the process's: 128^3 at 8 per cell, 10 steps.
BENCHMARK(solver_step<3>)
    ->ArgNames({"n", "ppc", "plain"})
    ->Args({128, 8, 0})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(10)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

}  // namespace

int main(int argc, char** argv) {
  mpapic::prefer_passive_wait(argv);  // as mpapic itself runs
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

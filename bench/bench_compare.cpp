// Speed of the comparison: FFTW spectra (plans made once, reused per frame) and
// resampling a 1M-cell unstructured mesh onto the comparison grid (locator + LSQ set-up,
// then per-frame sampling).
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <numbers>
#include <random>

#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>

#include "compare/compare_runs.hpp"
#include "compare/frame_measures.hpp"
#include "compare/resample.hpp"
#include "compare/spectra.hpp"
#include "data_formats/grid_frame.hpp"

using namespace mpapic::compare;

namespace {
SampleGrid periodic_grid(int dim, int n) {
  SampleGrid g;
  g.dim = dim;
  g.n = {n, n, dim == 3 ? n : 1};
  g.h = 1.0 / n;
  g.origin = {0.5 * g.h, 0.5 * g.h, dim == 3 ? 0.5 * g.h : 0.0};
  g.periodic = {true, true, dim == 3};
  return g;
}

void BM_ShellSpectrum(benchmark::State& state) {
  SampleGrid g = periodic_grid(int(state.range(0)), int(state.range(1)));
  std::mt19937 rng(1);
  std::normal_distribution<double> nd;
  std::vector<double> v(3 * g.size());
  for (auto& x : v) x = nd(rng);
  std::vector<std::uint8_t> valid(g.size(), 1);
  SpectralAnalyzer an(g, {false, false, false});
  for (auto _ : state) benchmark::DoNotOptimize(an.shell(v, valid));
  state.SetLabel(std::to_string(g.n[0]) + "^" + std::to_string(g.dim));
}
BENCHMARK(BM_ShellSpectrum)->Args({2, 512})->Args({2, 1024})->Args({3, 128})->Unit(benchmark::kMillisecond);

// A hex mesh of m x m x l cells on the unit square (l = 1: a one-cell-thick 2D mesh).
vtkSmartPointer<vtkUnstructuredGrid> hex_mesh(int m, int l) {
  auto ug = vtkSmartPointer<vtkUnstructuredGrid>::New();
  vtkNew<vtkPoints> pts;
  for (int k = 0; k <= l; ++k)
    for (int j = 0; j <= m; ++j)
      for (int i = 0; i <= m; ++i) pts->InsertNextPoint(double(i) / m, double(j) / m, double(k) / (l == 1 ? m : l));
  ug->SetPoints(pts);
  ug->AllocateExact(vtkIdType(m) * m * l, 8);
  auto id = [&](int i, int j, int k) { return vtkIdType((k * (m + 1) + j) * (m + 1) + i); };
  vtkNew<vtkDoubleArray> u;
  u->SetName("U");
  u->SetNumberOfComponents(3);
  for (int k = 0; k < l; ++k)
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) {
        vtkIdType c[8] = {id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k),
                          id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)};
        ug->InsertNextCell(VTK_HEXAHEDRON, 8, c);
        u->InsertNextTuple3(std::sin(i * 0.1), std::cos(j * 0.1), 0.0);
      }
  ug->GetCellData()->AddArray(u);
  return ug;
}

// 1M cells: 1000^2 x 1 (2D) or 100^3 (3D), onto 256^2 or 128^3.
void BM_Resample(benchmark::State& state) {
  int dim = int(state.range(0));
  auto mesh = dim == 2 ? hex_mesh(1000, 1) : hex_mesh(100, 100);
  SampleGrid g = periodic_grid(dim, dim == 2 ? 256 : 128);
  for (auto _ : state) {
    CellResampler rs(mesh, g);
    int nc;
    benchmark::DoNotOptimize(rs.sample(mesh, "U", nc));
  }
  state.SetLabel(std::to_string(mesh->GetNumberOfCells()) + " cells onto " + std::to_string(g.n[0]) + "^" + std::to_string(dim) +
                 " (set-up + one frame)");
}
BENCHMARK(BM_Resample)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond)->Iterations(1);

// Per-frame cost alone (the locator and reconstruction are reused across frames).
void BM_ResampleFrame(benchmark::State& state) {
  int dim = int(state.range(0));
  auto mesh = dim == 2 ? hex_mesh(1000, 1) : hex_mesh(100, 100);
  SampleGrid g = periodic_grid(dim, dim == 2 ? 256 : 128);
  CellResampler rs(mesh, g);
  for (auto _ : state) {
    int nc;
    benchmark::DoNotOptimize(rs.sample(mesh, "U", nc));
  }
}
BENCHMARK(BM_ResampleFrame)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond)->Iterations(3);
// One 3D frame measured for all three regions (gradient, Q, counts, moments, shell, line
// and microrotation spectra): the ABC flow plus noise, every axis periodic.
std::vector<double> abc_noise(const SampleGrid& g, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd;
  const double k = 2 * std::numbers::pi / (g.n[0] * g.h);
  std::vector<double> v(3 * g.size());
  for (std::size_t p = 0; p < g.size(); ++p) {
    auto x = g.point(p);
    v[3 * p] = std::sin(k * x[2]) + std::cos(k * x[1]) + noise * nd(rng);
    v[3 * p + 1] = std::sin(k * x[0]) + std::cos(k * x[2]) + noise * nd(rng);
    v[3 * p + 2] = std::sin(k * x[1]) + std::cos(k * x[0]) + noise * nd(rng);
  }
  return v;
}

void BM_FrameMeasure3D(benchmark::State& state) {
  SampleGrid g = periodic_grid(3, int(state.range(0)));
  SampledFrame f;
  f.velocity = abc_noise(g, 0.3, 1);
  f.microrotation = abc_noise(g, 0.3, 2);
  f.valid.assign(g.size(), 1);
  RegionMasks masks = region_masks(g, f.valid, 3);
  FrameMeasurer m(g, 0.25 * std::numbers::pi / g.h, 2.0, VortexRule{}, {});
  for (auto _ : state) benchmark::DoNotOptimize(m.measure(f, masks));
  state.SetLabel(std::to_string(g.n[0]) + "^3, whole + bulk + band");
}
BENCHMARK(BM_FrameMeasure3D)->Arg(64)->Arg(128)->Unit(benchmark::kMillisecond)->Iterations(2);

// mpapic compare end to end in 3D: two APIC-format runs of 3 frames each (reading the .vti
// files, measuring, images, Q volumes, writing metrics.json and the CSV files).
void BM_CompareRuns3D(benchmark::State& state) {
  const int n = int(state.range(0));
  namespace fs = std::filesystem;
  const fs::path root = fs::temp_directory_path() / ("mpapic_bench_compare_3d_" + std::to_string(n));
  fs::remove_all(root);
  fs::create_directories(root);
  const double L = 2 * std::numbers::pi, h = L / n;
  std::ofstream(root / "case.toml") << std::setprecision(17) << "[domain]\ndim = 3\nsize = [" << L << ", " << L << ", " << L << "]\ncells = [" << n << ", " << n
                                    << ", " << n << "]\nboundary = { x_min = \"periodic\", x_max = \"periodic\", y_min = \"periodic\", "
                                       "y_max = \"periodic\", z_min = \"periodic\", z_max = \"periodic\" }\n[time]\nend = 1.0\n"
                                       "output_interval = 0.5\n";
  SampleGrid g = periodic_grid(3, n);
  g.h = h;
  g.origin = {0.5 * h, 0.5 * h, 0.5 * h};
  for (auto [name, seed] : {std::pair{"ref", 1u}, std::pair{"test", 2u}}) {
    fs::create_directories(root / name);
    std::vector<mpapic::PvdEntry> entries;
    for (int s = 0; s < 3; ++s) {
      mpapic::GridFrame f;
      f.dim = 3;
      f.cells = {n, n, n};
      f.origin = {0.5 * h, 0.5 * h, 0.5 * h};
      f.spacing = {h, h, h};
      f.add("velocity", 3).values = abc_noise(g, 0.3, seed + 10 * s);
      f.add("microrotation", 3).values = abc_noise(g, 0.1, seed + 10 * s + 5);
      f.add("solid", 1);
      const std::string file = "fields_0000" + std::to_string(s) + ".vti";
      mpapic::write_vti(f, root / name / file);
      entries.push_back({0.5 * s, file});
    }
    mpapic::write_pvd(entries, root / name / "fields.pvd");
  }
  for (auto _ : state) {
    CompareOptions o;
    o.reference = root / "ref";
    o.tests = {root / "test"};
    o.out = root / "out";
    o.case_file = root / "case.toml";
    run_compare(o);
  }
  state.SetLabel(std::to_string(n) + "^3, 2 runs x 3 frames");
  fs::remove_all(root);
}
BENCHMARK(BM_CompareRuns3D)->Arg(64)->Arg(128)->Unit(benchmark::kMillisecond)->Iterations(1);
}  // namespace

BENCHMARK_MAIN();

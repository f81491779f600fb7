// Speed of the comparison: FFTW spectra (plans made once, reused per frame) and
// resampling a 1M-cell unstructured mesh onto the comparison grid (locator + LSQ set-up,
// then per-frame sampling).
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>

#include "compare/resample.hpp"
#include "compare/spectra.hpp"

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
}  // namespace

BENCHMARK_MAIN();

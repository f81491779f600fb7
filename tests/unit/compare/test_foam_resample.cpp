// A real OpenFOAM run (icoFoam cavity, two steps) resampled onto the matching case grid:
// every grid point is a cell centre of the mesh, so the resampled velocity must be the
// cell value OpenFOAM wrote (ASCII field file), to foamToVTK's float32 precision.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include <vtkUnstructuredGrid.h>

#include "compare/resample.hpp"
#include "data_formats/case_file.hpp"
#include "data_formats/foam_native.hpp"
#include "data_formats/foam_vtk.hpp"
#include "tests/support/openfoam_cavity.hpp"

namespace {
// The cavity tutorial's domain: [0, 0.1]^2 (20 x 20 cells, convertToMeters 0.1, 0.01
// thick), sampled on n x n cells.
mpapic::compare::SampleGrid cavity_grid(int n) {
  const std::string toml = "[domain]\ndim = 2\nsize = [0.1, 0.1]\ncells = [" + std::to_string(n) + ", " + std::to_string(n) +
                           "]\nboundary = { x_min = \"no-slip\", x_max = \"no-slip\", y_min = \"no-slip\", y_max = \"no-slip\" }\n"
                           "[time]\nend = 0.01\noutput_interval = 0.005\n";
  return mpapic::compare::sample_grid(mpapic::parse_case(toml, "cavity.toml").domain);
}
}  // namespace

TEST(FoamResample, MatchedMeshGivesOpenFoamCellValues) {
  auto dir = mpapic::testing::run_cavity("resample");
  if (dir.empty()) GTEST_SKIP() << "OpenFOAM (icoFoam, foamToVTK) not available";
  auto grid = cavity_grid(20);
  auto series = mpapic::list_foam_series(dir);
  auto mesh = mpapic::read_foam_internal(series.back().file);
  mpapic::compare::CellResampler rs(mesh, grid);
  int nc = 0;
  auto u = rs.sample(mesh, "U", nc);
  auto ascii = mpapic::testing::read_ascii_vector_field(dir / "0.01" / "U");
  ASSERT_EQ(ascii.size(), grid.size());
  double maxdiff = 0, maxval = 0;
  for (std::size_t p = 0; p < grid.size(); ++p) {
    ASSERT_TRUE(rs.inside()[p]);
    for (int q = 0; q < 2; ++q) {  // blockMesh numbers cells x fastest, like the grid
      maxdiff = std::max(maxdiff, std::abs(u[3 * p + q] - ascii[p][q]));
      maxval = std::max(maxval, std::abs(ascii[p][q]));
    }
  }
  EXPECT_GT(maxval, 1e-3);
  // float32 points: the cell centre is off the grid point by ~1e-9, times the gradient.
  EXPECT_LE(maxdiff, 1e-6 * maxval);
  std::filesystem::remove_all(dir);
}

// The cavity run on 2 ranks and left decomposed, resampled onto a grid whose points are
// not cell centres (15 x 15 over the 20 x 20 cells), so the least-squares gradient from
// the vertex neighbours enters every value: equal to the same run reconstructed, also
// beside the processor boundary at x = 0.05, where the decomposed mesh repeats its points,
// and at the grid points lying on cell faces (x, y = 0.01, 0.03, ...). Tried: with the
// repeated points unlinked the cells at the boundary lose their neighbours across it
// (1.7e-2 of the largest value off); with the locator's first cell kept on faces, 8e-2.
TEST(FoamResample, DecomposedCaseResamplesAsReconstructed) {
  namespace fs = std::filesystem;
  const fs::path dir = mpapic::testing::run_cavity_as_kept("resample_decomposed", 2, false);
  ASSERT_FALSE(dir.empty()) << "OpenFOAM (blockMesh, decomposePar, mpirun, icoFoam) did not run";
  const fs::path whole = dir.string() + "_whole";
  fs::remove_all(whole);
  fs::copy(dir, whole, fs::copy_options::recursive);
  ASSERT_EQ(std::system(("cd '" + whole.string() + "' && reconstructPar > log.reconstructPar 2>&1").c_str()), 0);
  for (int p : {0, 1}) fs::remove_all(whole / ("processor" + std::to_string(p)));

  const auto grid = cavity_grid(15);
  mpapic::FoamCaseReader decomposed(dir, "U"), reconstructed(whole, "U");
  ASSERT_TRUE(decomposed.layout().decomposed);
  auto d_mesh = decomposed.internal_mesh(2), r_mesh = reconstructed.internal_mesh(2);
  mpapic::compare::CellResampler d_rs(d_mesh, grid), r_rs(r_mesh, grid);
  int nc = 0;
  const auto d = d_rs.sample(d_mesh, "U", nc), r = r_rs.sample(r_mesh, "U", nc);
  double maxdiff = 0, maxval = 0, from_cell_value = 0;
  const auto cell_value = mpapic::testing::read_ascii_vector_field(whole / "0.01" / "U");
  for (std::size_t p = 0; p < grid.size(); ++p) {
    ASSERT_TRUE(d_rs.inside()[p] && r_rs.inside()[p]);
    auto x = grid.point(p);
    const std::size_t cell = std::size_t(x[1] / 0.005) * 20 + std::size_t(x[0] / 0.005);
    for (int q = 0; q < 2; ++q) {
      maxdiff = std::max(maxdiff, std::abs(d[3 * p + q] - r[3 * p + q]));
      maxval = std::max(maxval, std::abs(r[3 * p + q]));
      from_cell_value = std::max(from_cell_value, std::abs(r[3 * p + q] - cell_value[cell][q]));
    }
  }
  EXPECT_GT(maxval, 1e-3);
  EXPECT_GT(from_cell_value, 1e-2 * maxval);  // the gradient term is in play
  EXPECT_LE(maxdiff, 1e-12 * maxval);
  fs::remove_all(dir);
  fs::remove_all(whole);
}

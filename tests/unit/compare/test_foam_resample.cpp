// A real OpenFOAM run (icoFoam cavity, two steps) resampled onto the matching case grid:
// every grid point is a cell centre of the mesh, so the resampled velocity must be the
// cell value OpenFOAM wrote (ASCII field file), to foamToVTK's float32 precision.
#include <gtest/gtest.h>

#include <cmath>

#include <vtkUnstructuredGrid.h>

#include "compare/resample.hpp"
#include "data_formats/case_file.hpp"
#include "data_formats/foam_vtk.hpp"
#include "tests/support/openfoam_cavity.hpp"

TEST(FoamResample, MatchedMeshGivesOpenFoamCellValues) {
  auto dir = mpapic::testing::run_cavity("resample");
  if (dir.empty()) FAIL() << "OpenFOAM's icoFoam cavity did not run (icoFoam, foamToVTK and openfoam-examples: scripts/install_deps.sh)";
  // The cavity tutorial: 20 x 20 cells on [0, 0.1]^2 (convertToMeters 0.1), 0.01 thick.
  mpapic::Case c = mpapic::parse_case(R"(
[domain]
dim = 2
size = [0.1, 0.1]
cells = [20, 20]
boundary = { x_min = "no-slip", x_max = "no-slip", y_min = "no-slip", y_max = "no-slip" }
[time]
end = 0.01
output_interval = 0.005
)", "cavity.toml");
  auto grid = mpapic::compare::sample_grid(c.domain);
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

// Reading real foamToVTK output: an OpenFOAM run made here (icoFoam cavity, two steps).
#include <gtest/gtest.h>

#include <cmath>

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkPointData.h>
#include <vtkUnstructuredGrid.h>

#include "data_formats/foam_vtk.hpp"
#include "tests/support/openfoam_cavity.hpp"

namespace fs = std::filesystem;

// Checks: the series lists every written time with its time value; the internal mesh
// holds the CELL values OpenFOAM wrote (to the float32 precision of foamToVTK), for the
// XML (.vtm.series) and the legacy (.vtk.series) output; the point-data copies are dropped.
TEST(FoamVtk, ReadsCellValuesOpenFoamWrote) {
  fs::path dir = mpapic::testing::run_cavity("reader");
  if (dir.empty()) GTEST_SKIP() << "OpenFOAM (icoFoam, foamToVTK) not available";
  auto ascii = mpapic::testing::read_ascii_vector_field(dir / "0.01" / "U");
  ASSERT_EQ(ascii.size(), 400u);

  auto series = mpapic::list_foam_series(dir);  // finds VTK/ itself
  ASSERT_EQ(series.size(), 3u);
  EXPECT_DOUBLE_EQ(series[0].time, 0.0);
  EXPECT_NEAR(series[2].time, 0.01, 1e-12);
  EXPECT_EQ(series[2].file.extension(), ".vtm");

  fs::path legacy_series, vtm_series;
  for (auto& e : fs::directory_iterator(dir / "VTK")) {
    if (e.path().string().ends_with(".vtk.series")) legacy_series = e.path();
    if (e.path().string().ends_with(".vtm.series")) vtm_series = e.path();
  }
  ASSERT_FALSE(legacy_series.empty());
  ASSERT_FALSE(vtm_series.empty());
  // With only the legacy series present the reader falls back to it (and repairs
  // v1912's names, which lack the case prefix).
  fs::rename(vtm_series, dir / "hidden.vtm.series");
  auto legacy = mpapic::list_foam_series(dir / "VTK");
  fs::rename(dir / "hidden.vtm.series", vtm_series);
  ASSERT_EQ(legacy.size(), 3u);
  EXPECT_EQ(legacy[2].file.extension(), ".vtk");

  for (auto& file : {series[2].file, legacy[2].file}) {
    auto mesh = mpapic::read_foam_internal(file);
    ASSERT_EQ(mesh->GetNumberOfCells(), 400) << file;
    EXPECT_EQ(mesh->GetPointData()->GetNumberOfArrays(), 0) << file;
    vtkDataArray* u = mesh->GetCellData()->GetArray("U");
    ASSERT_NE(u, nullptr) << file;
    ASSERT_EQ(u->GetNumberOfComponents(), 3);
    const auto d = mpapic::testing::field_difference(u, ascii);
    EXPECT_GT(d.largest_value, 1e-3);  // the lid has set the fluid moving
    EXPECT_LE(d.largest_difference, 1e-7 * d.largest_value) << file;
  }
  EXPECT_THROW(mpapic::read_foam_internal(dir / "VTK" / "nothing.vtm"), std::runtime_error);
  EXPECT_THROW(mpapic::list_foam_series(dir / "constant"), std::runtime_error);
  fs::remove_all(dir);
}

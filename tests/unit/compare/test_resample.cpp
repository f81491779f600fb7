// Resampling cell data of an unstructured mesh onto the comparison grid.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include "compare/resample.hpp"
#include "data_formats/foam_vtk.hpp"

using namespace mpapic::compare;
namespace fs = std::filesystem;

namespace {
double linear(const double* x) { return 1.0 + 2.0 * x[0] - 3.0 * x[1] + 0.5 * x[2]; }

// Unit cube of m^3 cells (origin 0, edge 1/m): hexes for x < 1/2, each other hex split
// into 6 tets (Kuhn). With `thin`, one cell thick in z (a 2D OpenFOAM mesh), hexes only.
vtkSmartPointer<vtkUnstructuredGrid> mixed_mesh(int m, bool thin) {
  auto ug = vtkSmartPointer<vtkUnstructuredGrid>::New();
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  int mz = thin ? 1 : m;
  auto pid = [&](int i, int j, int k) { return vtkIdType((k * (m + 1) + j) * (m + 1) + i); };
  for (int k = 0; k <= mz; ++k)
    for (int j = 0; j <= m; ++j)
      for (int i = 0; i <= m; ++i) pts->InsertNextPoint(double(i) / m, double(j) / m, thin ? 0.1 * k : double(k) / m);
  ug->SetPoints(pts);
  for (int k = 0; k < mz; ++k)
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) {
        vtkIdType c[8] = {pid(i, j, k), pid(i + 1, j, k), pid(i + 1, j + 1, k), pid(i, j + 1, k),
                          pid(i, j, k + 1), pid(i + 1, j, k + 1), pid(i + 1, j + 1, k + 1), pid(i, j + 1, k + 1)};
        if (thin || 2 * i < m) {
          ug->InsertNextCell(VTK_HEXAHEDRON, 8, c);
        } else {
          // Kuhn: 6 tets along the diagonal 0 -> 6.
          const int t[6][4] = {{0, 1, 2, 6}, {0, 2, 3, 6}, {0, 3, 7, 6}, {0, 7, 4, 6}, {0, 4, 5, 6}, {0, 5, 1, 6}};
          for (auto& tt : t) {
            vtkIdType ids[4] = {c[tt[0]], c[tt[1]], c[tt[2]], c[tt[3]]};
            ug->InsertNextCell(VTK_TETRA, 4, ids);
          }
        }
      }
  // Cell data: the linear field at the cell's vertex mean; point data under the same name:
  // a decoy (the negated field) that must never be picked.
  vtkNew<vtkDoubleArray> cu, pu;
  cu->SetName("U"), pu->SetName("U");
  cu->SetNumberOfComponents(3), pu->SetNumberOfComponents(3);
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < ug->GetNumberOfCells(); ++c) {
    ug->GetCellPoints(c, ids);
    double x[3] = {0, 0, 0}, y[3];
    for (vtkIdType q = 0; q < ids->GetNumberOfIds(); ++q) {
      ug->GetPoint(ids->GetId(q), y);
      for (int a = 0; a < 3; ++a) x[a] += y[a] / ids->GetNumberOfIds();
    }
    double f = linear(x);
    cu->InsertNextTuple3(f, 2 * f, -f);
  }
  for (vtkIdType p = 0; p < ug->GetNumberOfPoints(); ++p) {
    double f = -linear(ug->GetPoint(p));
    pu->InsertNextTuple3(f, f, f);
  }
  ug->GetCellData()->AddArray(cu);
  ug->GetPointData()->AddArray(pu);
  return ug;
}

void write_as_foam(vtkUnstructuredGrid* ug, const fs::path& dir) {
  fs::create_directories(dir / "VTK/case_1");
  vtkNew<vtkXMLUnstructuredGridWriter> w;
  w->SetFileName((dir / "VTK/case_1/internal.vtu").c_str());
  w->SetInputData(ug);
  w->Write();
  std::ofstream(dir / "VTK/case_1.vtm") << "<?xml version='1.0'?>\n<VTKFile type='vtkMultiBlockDataSet' version='1.0'>\n"
                                           "<vtkMultiBlockDataSet>\n<DataSet name='internal' file='case_1/internal.vtu' />\n"
                                           "</vtkMultiBlockDataSet>\n</VTKFile>\n";
  std::ofstream(dir / "VTK/case.vtm.series") << R"({"file-series-version":"1.0","files":[{"name":"case_1.vtm","time":0.5}]})";
}
}  // namespace

// Physics/numerics: a linear field stored as cell data on hexes and tets is reproduced
// exactly at every grid point inside the mesh (cell value + least-squares gradient);
// the point-data decoy of the same name is never used; points outside are flagged.
TEST(Resample, LinearFieldOnHexesAndTetsIsExactAndOutsideIsMasked) {
  fs::path dir = fs::temp_directory_path() / "mpapic_test_resample";
  fs::remove_all(dir);
  write_as_foam(mixed_mesh(6, false), dir);
  auto series = mpapic::list_foam_series(dir);
  ASSERT_EQ(series.size(), 1u);
  EXPECT_DOUBLE_EQ(series[0].time, 0.5);
  auto mesh = mpapic::read_foam_internal(series[0].file);
  EXPECT_EQ(mesh->GetPointData()->GetNumberOfArrays(), 0);  // the interpolated copies are gone

  SampleGrid g;
  g.dim = 3;
  g.n = {14, 13, 12};
  g.h = 0.1;
  g.origin = {-0.15, -0.13, -0.07};  // grid reaches outside the unit cube on every side
  CellResampler rs(mesh, g);
  int nc = 0;
  auto u = rs.sample(mesh, "U", nc);
  ASSERT_EQ(nc, 3);
  int inside = 0, outside = 0;
  for (std::size_t p = 0; p < g.size(); ++p) {
    auto x = g.point(p);
    bool in = x[0] > 0 && x[0] < 1 && x[1] > 0 && x[1] < 1 && x[2] > 0 && x[2] < 1;
    ASSERT_EQ(bool(rs.inside()[p]), in) << x[0] << " " << x[1] << " " << x[2];
    if (!in) {
      ++outside;
      continue;
    }
    ++inside;
    double f = linear(x.data());
    EXPECT_NEAR(u[3 * p], f, 1e-10);
    EXPECT_NEAR(u[3 * p + 1], 2 * f, 1e-10);
    EXPECT_NEAR(u[3 * p + 2], -f, 1e-10);
  }
  EXPECT_GT(inside, 500);
  EXPECT_GT(outside, 500);
  EXPECT_THROW(rs.sample(mesh, "p", nc), std::runtime_error);
  fs::remove_all(dir);
}

// A 2D case: the mesh is one cell thick in z; the grid samples its mid-plane and a field
// linear in x, y is exact.
TEST(Resample, OneCellThickMeshIn2D) {
  auto mesh = mixed_mesh(8, true);
  SampleGrid g;
  g.dim = 2;
  g.n = {10, 10, 1};
  g.h = 0.1;
  g.origin = {0.05, 0.05, 0.0};
  CellResampler rs(mesh, g);
  int nc;
  auto u = rs.sample(mesh, "U", nc);
  for (std::size_t p = 0; p < g.size(); ++p) {
    ASSERT_TRUE(rs.inside()[p]);
    auto x = g.point(p);
    x[2] = 0.05;
    EXPECT_NEAR(u[3 * p], linear(x.data()), 1e-10);
  }
}

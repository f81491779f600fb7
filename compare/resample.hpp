#pragma once
// Resampling an unstructured finite-volume mesh's CELL data onto the comparison grid.
// Each grid point is located in its cell with a vtkStaticCellLocator; the value there is
// the cell value plus a least-squares gradient (from the cells sharing a vertex) times the
// offset from the cell centre: exact for linear fields, the cell value itself at the
// cell centre (a matched mesh). Points outside the mesh are flagged invalid. See
// compare/resample.md.

#include <cstdint>
#include <string>
#include <vector>

#include <vtkSmartPointer.h>

#include "compare/sampled_field.hpp"

class vtkUnstructuredGrid;
class vtkStaticCellLocator;

namespace mpapic::compare {

class CellResampler {
 public:
  // Builds the locator and reconstruction for `mesh` once; frames of a static mesh reuse it.
  CellResampler(vtkUnstructuredGrid* mesh, const SampleGrid& grid);
  ~CellResampler();

  // True when `mesh` has the same cells and points as the one this was built for.
  bool same_mesh(vtkUnstructuredGrid* mesh) const;
  // 1 where the grid point lies inside a cell of the mesh.
  const std::vector<std::uint8_t>& inside() const { return inside_; }
  // Samples the cell-data array `name` of `mesh` (components per point in the result;
  // 0 outside). Throws std::runtime_error when the array is missing.
  std::vector<double> sample(vtkUnstructuredGrid* mesh, const std::string& name, int& components) const;

 private:
  SampleGrid grid_;
  int rec_dim_;                          // axes the reconstruction uses (2 for a one-cell-thick 2D mesh)
  vtkIdType cells_ = 0, points_ = 0;
  std::vector<double> centre_;           // 3 per cell
  std::vector<vtkIdType> nb_start_, nb_; // vertex neighbours of each cell (CSR)
  std::vector<double> minv_;             // 9 per cell: inverse weighted least-squares matrix
  std::vector<vtkIdType> cell_of_point_; // -1 outside
  std::vector<std::uint8_t> inside_;
};

// "" when the mesh spans the case domain (the grid's cells, not only their centres) on
// every axis the grid uses, else what it leaves out, e.g. "y from 1 to 1.5 (the mesh
// spans y 0 .. 1)". A grid point outside the mesh is masked like a solid's: a mesh short
// of the domain would silently shrink what is compared. Tolerance 1e-3 h (float32 points).
std::string uncovered_domain(vtkUnstructuredGrid* mesh, const SampleGrid& grid);

}  // namespace mpapic::compare

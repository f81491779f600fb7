#pragma once
// foamToVTK output: the time series (<case>.vtm.series, or <case>.vtk.series with
// -legacy) and the internal mesh of one time with its CELL data. foamToVTK writes each
// field twice under one name, as cell data (the finite-volume solution) and as point data
// interpolated to the mesh points; we keep the cell data and drop the point data on
// purpose, so no VTK filter can silently pick the interpolated copy.

#include <filesystem>
#include <string>
#include <vector>

#include <vtkSmartPointer.h>

class vtkUnstructuredGrid;

namespace mpapic {

struct FoamSeriesEntry {
  double time = 0.0;
  std::filesystem::path file;  // absolute path of the .vtm (XML) or .vtk (legacy) file
};

// Lists the frames under a foamToVTK directory (RUN/openfoam/VTK or RUN/openfoam):
// the .vtm.series if there is one, else the .vtk.series, sorted by time.
// Throws std::runtime_error naming the directory or file when nothing readable is there.
std::vector<FoamSeriesEntry> list_foam_series(const std::filesystem::path& dir);

// The internal mesh of one frame (.vtm -> its 'internal' .vtu; .vtk -> the legacy file)
// with only cell data left. Throws std::runtime_error naming the file.
vtkSmartPointer<vtkUnstructuredGrid> read_foam_internal(const std::filesystem::path& file);

}  // namespace mpapic

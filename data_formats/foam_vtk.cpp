#include "data_formats/foam_vtk.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "data_formats/json_file.hpp"
#include "data_formats/vtk_xml.hpp"
#include <vtkCellData.h>
#include <vtkPointData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridReader.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUtilities.h>

namespace mpapic {
namespace fs = std::filesystem;

namespace {

// <case>.vtm.series / <case>.vtk.series are JSON: {"files": [{"name": ..., "time": ...}]}.
std::vector<FoamSeriesEntry> read_series(const fs::path& series, const std::string& ext) {
  nlohmann::json j = read_json_file(series);
  if (!j.contains("files") || !j["files"].is_array())
    throw std::runtime_error(series.string() + ": expected a \"files\" array");
  // "<case>" from "<case>.vtk.series": OpenFOAM v1912 writes legacy names without it ("_20").
  std::string stem = series.filename().string();
  stem = stem.substr(0, stem.size() - std::string(ext + ".series").size());
  std::vector<FoamSeriesEntry> out;
  for (auto& f : j["files"]) {
    if (!f.is_object() || !f.contains("name") || !f["name"].is_string() || !f.contains("time") || !f["time"].is_number())
      throw std::runtime_error(series.string() + ": each entry needs a string \"name\" and a numeric \"time\"");
    fs::path file = series.parent_path() / f["name"].get<std::string>();
    if (!fs::exists(file)) file = series.parent_path() / (stem + f["name"].get<std::string>() + ext);
    if (!fs::exists(file))
      throw std::runtime_error(series.string() + ": lists " + f["name"].get<std::string>() +
                               ", which does not exist");
    out.push_back({f["time"].get<double>(), fs::absolute(file)});
  }
  std::sort(out.begin(), out.end(), [](auto& a, auto& b) { return a.time < b.time; });
  if (out.empty()) throw std::runtime_error(series.string() + ": lists no files");
  return out;
}

// A VTK XML file starts with "<?xml" or "<VTKFile": checked first, so a truncated or
// foreign file gets our message instead of a page of VTK parser errors.
void require_xml(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::string head(64, '\0');
  in.read(head.data(), head.size());
  head.resize(in.gcount());
  auto b = head.find_first_not_of(" \t\r\n");
  if (b == std::string::npos || (head.compare(b, 5, "<?xml") != 0 && head.compare(b, 8, "<VTKFile") != 0))
    throw std::runtime_error(file.string() + ": not a VTK XML file");
}

vtkSmartPointer<vtkUnstructuredGrid> cells_only(vtkUnstructuredGrid* grid, const fs::path& file) {
  if (!grid || grid->GetNumberOfCells() == 0)
    throw std::runtime_error(file.string() + ": no cells (not a readable unstructured grid)");
  auto out = vtkSmartPointer<vtkUnstructuredGrid>::New();
  out->ShallowCopy(grid);
  out->GetPointData()->Initialize();  // the interpolated copies: dropped on purpose
  return out;
}

}  // namespace

std::vector<FoamSeriesEntry> list_foam_series(const fs::path& dir_in) {
  fs::path dir = dir_in;
  if (!fs::is_directory(dir)) throw std::runtime_error(dir.string() + ": no such directory");
  if (fs::is_directory(dir / "VTK")) dir = dir / "VTK";
  fs::path vtm, vtk;
  for (auto& e : fs::directory_iterator(dir)) {
    std::string n = e.path().filename().string();
    auto ends = [&](const std::string& s) { return n.size() > s.size() && n.compare(n.size() - s.size(), s.size(), s) == 0; };
    if (ends(".vtm.series")) vtm = e.path();
    if (ends(".vtk.series")) vtk = e.path();
  }
  if (!vtm.empty()) return read_series(vtm, ".vtm");
  if (!vtk.empty()) return read_series(vtk, ".vtk");
  throw std::runtime_error(dir.string() + ": no foamToVTK series (*.vtm.series or *.vtk.series)");
}

vtkSmartPointer<vtkUnstructuredGrid> read_foam_internal(const fs::path& file) {
  if (!fs::exists(file)) throw std::runtime_error(file.string() + ": no such file");
  if (file.extension() == ".vtk") {
    vtkNew<vtkUnstructuredGridReader> reader;
    reader->SetFileName(file.c_str());
    reader->ReadAllScalarsOn();
    reader->ReadAllVectorsOn();
    reader->ReadAllFieldsOn();
    reader->Update();
    return cells_only(reader->GetOutput(), file);
  }
  require_xml(file);
  require_shallow_xml(file);
  vtkXMLDataElement* root = vtkXMLUtilities::ReadElementFromFile(file.c_str());
  if (!root) throw std::runtime_error(file.string() + ": not a readable .vtm (XML) file");
  std::string internal;
  vtkXMLDataElement* mb = root->FindNestedElementWithName("vtkMultiBlockDataSet");
  for (int i = 0; mb && i < mb->GetNumberOfNestedElements(); ++i) {
    vtkXMLDataElement* e = mb->GetNestedElement(i);
    const char* name = e->GetAttribute("name");
    const char* f = e->GetAttribute("file");
    if (std::string(e->GetName()) == "DataSet" && f && (!name || std::string(name) == "internal")) {
      internal = f;
      break;
    }
  }
  root->Delete();
  if (internal.empty()) throw std::runtime_error(file.string() + ": no 'internal' data set in the multiblock");
  fs::path vtu = file.parent_path() / internal;
  if (!fs::exists(vtu)) throw std::runtime_error(file.string() + ": refers to " + vtu.string() + ", which does not exist");
  require_xml(vtu);
  require_shallow_xml(vtu);
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName(vtu.c_str());
  reader->Update();
  return cells_only(reader->GetOutput(), vtu);
}

}  // namespace mpapic

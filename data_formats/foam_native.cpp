#include "data_formats/foam_native.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

#include <vtkCallbackCommand.h>
#include <vtkCellData.h>
#include <vtkCommand.h>
#include <vtkCompositeDataSet.h>
#include <vtkDoubleArray.h>
#include <vtkDummyController.h>
#include <vtkInformation.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkNew.h>
#include <vtkPOpenFOAMReader.h>
#include <vtkPointData.h>
#include <vtkUnstructuredGrid.h>

namespace mpapic {
namespace fs = std::filesystem;

namespace {

// A time folder's name is a number ("0", "0.05", "1e-05"); "0.orig" is not.
bool time_value(const std::string& name, double& t) {
  if (name.empty()) return false;
  char* end = nullptr;
  t = std::strtod(name.c_str(), &end);
  return end == name.c_str() + name.size() && std::isfinite(t);
}

struct TimeFolders {
  std::vector<std::string> names;
  std::vector<double> times;
};

// The time folders under `base` that hold the field file, in time order.
TimeFolders time_folders(const fs::path& base, const std::string& field) {
  std::vector<std::pair<double, std::string>> found;
  std::error_code ec;
  for (auto& e : fs::directory_iterator(base, ec)) {
    double t;
    const std::string name = e.path().filename().string();
    // (writeCompression on: U.gz)
    if (e.is_directory() && time_value(name, t) && (fs::is_regular_file(e.path() / field) || fs::is_regular_file(e.path() / (field + ".gz"))))
      found.emplace_back(t, name);
  }
  std::sort(found.begin(), found.end());
  TimeFolders out;
  for (auto& [t, n] : found) out.times.push_back(t), out.names.push_back(n);
  return out;
}

int count_processors(const fs::path& dir) {
  int n = 0;
  while (fs::is_directory(dir / ("processor" + std::to_string(n)))) ++n;
  return n;
}

bool has_mesh(const fs::path& base) { return fs::is_regular_file(base / "constant/polyMesh/faces") || fs::is_regular_file(base / "constant/polyMesh/faces.gz"); }

// Binary files say how wide their labels and scalars are (header arch
// "LSB;label=32;scalar=64", OpenFOAM's default build); VTK's reader must be told.
struct Widths {
  bool label64 = false, scalar64 = true;
};
Widths binary_widths(const fs::path& field_file) {
  std::ifstream in(field_file, std::ios::binary);
  std::string head(4096, '\0');
  in.read(head.data(), head.size());
  head.resize(std::size_t(in.gcount()));
  Widths w;
  const auto arch = head.find("arch");
  if (arch == std::string::npos) return w;
  const std::string a = head.substr(arch, head.find('\n', arch) - arch);  // the arch line
  w.label64 = a.find("label=64") != std::string::npos;
  w.scalar64 = a.find("scalar=32") == std::string::npos;
  return w;
}

// VTK reports a reader's trouble through ErrorEvent / WarningEvent; caught here, it goes
// into our message instead of VTK's output window.
void keep_message(vtkObject*, unsigned long, void* client, void* call) {
  auto* text = static_cast<std::string*>(client);
  if (call) *text += std::string(static_cast<const char*>(call)) + " ";
}

}  // namespace

bool is_foam_case(const fs::path& dir) { return fs::is_regular_file(dir / "system/controlDict"); }

FoamCaseLayout inspect_foam_case(const fs::path& dir, const std::string& field) {
  const std::string where = dir.string() + ": ";
  if (!fs::is_directory(dir)) throw std::runtime_error(where + "no such folder");
  if (!is_foam_case(dir)) throw std::runtime_error(where + "not an OpenFOAM case (no system/controlDict)");
  FoamCaseLayout l;
  l.dir = fs::absolute(dir).lexically_normal();
  l.processors = count_processors(dir);
  const bool reconstructed_mesh = has_mesh(dir), decomposed_mesh = l.processors > 0 && has_mesh(dir / "processor0");
  if (!reconstructed_mesh && !decomposed_mesh)
    throw std::runtime_error(where + "no mesh: neither constant/polyMesh nor processor0/constant/polyMesh (run blockMesh, or "
                             "decomposePar for a decomposed case)");
  TimeFolders top = reconstructed_mesh ? time_folders(dir, field) : TimeFolders{};
  TimeFolders proc = decomposed_mesh ? time_folders(dir / "processor0", field) : TimeFolders{};
  if (top.names.empty() && proc.names.empty())
    throw std::runtime_error(where + "no time folder holds the field " + field + (l.processors ? " (looked in it and in processor0/)" : "") +
                             ": has the solver run? (another name for the velocity: --foam-velocity NAME)");
  l.decomposed = proc.names.size() > top.names.size();
  const TimeFolders& use = l.decomposed ? proc : top;
  if (l.decomposed)
    for (int p = 1; p < l.processors; ++p) {
      const fs::path pd = dir / ("processor" + std::to_string(p));
      if (!has_mesh(pd)) throw std::runtime_error(pd.string() + ": no constant/polyMesh (an incomplete decomposition)");
      if (time_folders(pd, field).names != proc.names)
        throw std::runtime_error(pd.string() + ": holds other time folders of " + field + " than processor0 (an incomplete run?)");
    }
  l.time_names = use.names;
  l.times = use.times;
  return l;
}

struct FoamCaseReader::Vtk {
  std::string messages;  // first: it outlives the reader that writes into it
  vtkNew<vtkDummyController> controller;  // one process reads every processor* folder
  vtkNew<vtkCallbackCommand> listener;
  vtkNew<vtkPOpenFOAMReader> reader;
  std::vector<double> reader_times;
};

FoamCaseReader::FoamCaseReader(const fs::path& dir, const std::string& field)
    : layout_(inspect_foam_case(dir, field)), field_(field), vtk_(std::make_unique<Vtk>()) {
  auto& r = *vtk_->reader;
  vtk_->listener->SetCallback(keep_message);
  vtk_->listener->SetClientData(&vtk_->messages);
  r.AddObserver(vtkCommand::ErrorEvent, vtk_->listener);
  r.AddObserver(vtkCommand::WarningEvent, vtk_->listener);
  r.SetController(vtk_->controller);
  r.SetFileName((layout_.dir / "system/controlDict").c_str());
  r.SetCaseType(layout_.decomposed ? vtkPOpenFOAMReader::DECOMPOSED_CASE : vtkPOpenFOAMReader::RECONSTRUCTED_CASE);
  r.SkipZeroTimeOff();            // t = 0 is a frame like any other
  r.CreateCellToPointOff();       // the cell data is the finite-volume solution: no interpolated copy
  r.ReadZonesOff();
  r.DecomposePolyhedraOff();      // one VTK cell per OpenFOAM cell
  const fs::path base = layout_.decomposed ? layout_.dir / "processor0" : layout_.dir;
  const Widths widths = binary_widths(base / layout_.time_names.back() / field);
  r.SetUse64BitFloats(widths.scalar64);
  r.SetUse64BitLabels(widths.label64);
  r.ListTimeStepsByControlDictOff();
  r.UpdateInformation();
  if (!vtk_->messages.empty()) throw std::runtime_error(layout_.dir.string() + ": VTK's OpenFOAM reader: " + vtk_->messages);
  r.DisableAllCellArrays();
  r.DisableAllPointArrays();
  r.DisableAllLagrangianArrays();
  r.SetCellArrayStatus(field.c_str(), 1);
  if (vtkDoubleArray* tv = r.GetTimeValues())
    for (vtkIdType i = 0; i < tv->GetNumberOfTuples(); ++i) vtk_->reader_times.push_back(tv->GetValue(i));
}

FoamCaseReader::~FoamCaseReader() = default;

fs::path FoamCaseReader::time_folder(std::size_t i) const {
  return (layout_.decomposed ? layout_.dir / "processor*" : layout_.dir) / layout_.time_names.at(i);
}

vtkSmartPointer<vtkUnstructuredGrid> FoamCaseReader::internal_mesh(std::size_t i) {
  const double t = layout_.times.at(i);
  const std::string where = time_folder(i).string() + ": ";
  // The reader's own time value for this folder (it lists the same folders).
  auto near = std::find_if(vtk_->reader_times.begin(), vtk_->reader_times.end(),
                           [&](double rt) { return std::abs(rt - t) <= 1e-12 * std::max(1.0, std::abs(t)); });
  if (near == vtk_->reader_times.end()) throw std::runtime_error(where + "VTK's OpenFOAM reader does not list this time");
  vtk_->messages.clear();
  vtk_->reader->UpdateTimeStep(*near);
  vtkMultiBlockDataSet* blocks = vtk_->reader->GetOutput();
  vtkUnstructuredGrid* internal = nullptr;
  for (unsigned b = 0; blocks && b < blocks->GetNumberOfBlocks(); ++b) {
    const char* name = blocks->HasMetaData(b) ? blocks->GetMetaData(b)->Get(vtkCompositeDataSet::NAME()) : nullptr;
    if (name && std::string(name) == "internalMesh") internal = vtkUnstructuredGrid::SafeDownCast(blocks->GetBlock(b));
  }
  const std::string vtk_says = vtk_->messages.empty() ? "" : " (VTK's OpenFOAM reader: " + vtk_->messages + ")";
  if (!internal || internal->GetNumberOfCells() == 0) throw std::runtime_error(where + "no internal mesh read" + vtk_says);
  if (!internal->GetCellData()->GetArray(field_.c_str()))
    throw std::runtime_error(where + "the cell field " + field_ + " could not be read" + vtk_says);
  auto out = vtkSmartPointer<vtkUnstructuredGrid>::New();
  out->ShallowCopy(internal);
  out->GetPointData()->Initialize();
  return out;
}

}  // namespace mpapic

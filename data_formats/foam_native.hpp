#pragma once
// An OpenFOAM case read as OpenFOAM users keep it: its time folders, reconstructed or
// decomposed (processor*/), ascii or binary (label and scalar widths from the files' arch
// line), through VTK's own OpenFOAM reader (the one ParaView uses). Only the internal mesh
// and its cell data are read: no foamToVTK, no reconstructPar. VTK 9.1's reader holds
// points and fields as float32, the precision foamToVTK writes too (compare/resample.md
// gives the measured difference).

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <vtkSmartPointer.h>

class vtkUnstructuredGrid;

namespace mpapic {

// What a folder holds as an OpenFOAM case, found without reading a mesh.
struct FoamCaseLayout {
  std::filesystem::path dir;
  bool decomposed = false;              // read from processor*/ (as the parallel run left it)
  int processors = 0;                   // processor* folders found (0: none)
  std::vector<std::string> time_names;  // time folders holding the field, in time order
  std::vector<double> times;
};

// True when `dir` has system/controlDict: what makes a folder an OpenFOAM case.
bool is_foam_case(const std::filesystem::path& dir);

// The layout compare reads: system/controlDict, a mesh (constant/polyMesh, or
// processor0/constant/polyMesh), and the time folders holding `field`. When both the
// reconstructed and the decomposed folders hold it, the one with more time folders is
// read (the reconstructed one on a tie: one mesh, read faster). Throws std::runtime_error
// naming the folder and what is missing.
FoamCaseLayout inspect_foam_case(const std::filesystem::path& dir, const std::string& field);

// Reads the internal mesh of one case at each of its times, with the one cell field.
// VTK's reader keeps the mesh between times (a static mesh is read once).
class FoamCaseReader {
 public:
  FoamCaseReader(const std::filesystem::path& dir, const std::string& field);
  ~FoamCaseReader();
  FoamCaseReader(const FoamCaseReader&) = delete;
  FoamCaseReader& operator=(const FoamCaseReader&) = delete;

  const FoamCaseLayout& layout() const { return layout_; }
  // The internal mesh at layout().times[i] with its cell array `field` and nothing else.
  // A decomposed case's processor meshes come as one mesh, processor after processor,
  // the points of their shared faces repeated (compare/resample.cpp links them). Throws
  // std::runtime_error naming the time folder (and VTK's message).
  vtkSmartPointer<vtkUnstructuredGrid> internal_mesh(std::size_t i);
  // Where frame i lives, for messages: DIR/<time> or DIR/processor*/<time>.
  std::filesystem::path time_folder(std::size_t i) const;

 private:
  struct Vtk;
  FoamCaseLayout layout_;
  std::string field_;
  std::unique_ptr<Vtk> vtk_;
};

}  // namespace mpapic

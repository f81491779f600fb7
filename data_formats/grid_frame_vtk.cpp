#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkXMLImageDataReader.h>
#include <vtkXMLImageDataWriter.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLUtilities.h>

#include "data_formats/grid_frame.hpp"

namespace mpapic {

const FieldArray* GridFrame::find(const std::string& name) const {
  for (auto& a : arrays)
    if (a.name == name) return &a;
  return nullptr;
}

FieldArray& GridFrame::add(const std::string& name, int components) {
  arrays.push_back({name, components, std::vector<double>(point_count() * components, 0.0)});
  return arrays.back();
}

void write_vti(const GridFrame& frame, const std::filesystem::path& file) {
  vtkNew<vtkImageData> image;
  image->SetDimensions(frame.cells[0], frame.cells[1], frame.cells[2]);
  image->SetOrigin(frame.origin.data());
  image->SetSpacing(frame.spacing.data());
  for (auto& a : frame.arrays) {
    if (a.values.size() != frame.point_count() * a.components)
      throw std::runtime_error(file.string() + ": field " + a.name + " has the wrong size");
    vtkNew<vtkDoubleArray> arr;
    arr->SetName(a.name.c_str());
    arr->SetNumberOfComponents(a.components);
    arr->SetNumberOfTuples(static_cast<vtkIdType>(frame.point_count()));
    std::copy(a.values.begin(), a.values.end(), arr->GetPointer(0));
    image->GetPointData()->AddArray(arr);
  }
  vtkNew<vtkXMLImageDataWriter> writer;
  writer->SetFileName(file.c_str());
  writer->SetInputData(image);
  writer->SetDataModeToAppended();
  writer->SetCompressorTypeToZLib();
  writer->EncodeAppendedDataOff();
  if (writer->Write() != 1) throw std::runtime_error(file.string() + ": VTK could not write the file");
}

GridFrame read_vti(const std::filesystem::path& file) {
  if (!std::filesystem::exists(file)) throw std::runtime_error(file.string() + ": no such file");
  vtkNew<vtkXMLImageDataReader> reader;
  reader->SetFileName(file.c_str());
  reader->Update();
  vtkImageData* image = reader->GetOutput();
  if (!image || image->GetNumberOfPoints() == 0)
    throw std::runtime_error(file.string() + ": not a readable VTK ImageData file");
  GridFrame f;
  int dims[3];
  image->GetDimensions(dims);
  f.cells = {dims[0], dims[1], dims[2]};
  f.dim = dims[2] > 1 ? 3 : 2;
  image->GetOrigin(f.origin.data());
  image->GetSpacing(f.spacing.data());
  vtkPointData* pd = image->GetPointData();
  for (int i = 0; i < pd->GetNumberOfArrays(); ++i) {
    vtkDataArray* arr = pd->GetArray(i);
    if (!arr || !arr->GetName()) continue;
    FieldArray& a = f.add(arr->GetName(), arr->GetNumberOfComponents());
    for (vtkIdType p = 0; p < arr->GetNumberOfTuples(); ++p)
      for (int c = 0; c < a.components; ++c) a.values[p * a.components + c] = arr->GetComponent(p, c);
  }
  return f;
}

void write_pvd(const std::vector<PvdEntry>& entries, const std::filesystem::path& file) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error(file.string() + ": cannot write");
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n";
  out << std::setprecision(17);
  for (auto& e : entries)
    out << "    <DataSet timestep=\"" << e.time << "\" group=\"\" part=\"0\" file=\"" << e.file.generic_string() << "\"/>\n";
  out << "  </Collection>\n</VTKFile>\n";
}

std::vector<PvdEntry> read_pvd(const std::filesystem::path& file) {
  vtkXMLDataElement* root = vtkXMLUtilities::ReadElementFromFile(file.c_str());
  if (!root) throw std::runtime_error(file.string() + ": not a readable .pvd (XML) file");
  std::vector<PvdEntry> out;
  vtkXMLDataElement* coll = root->FindNestedElementWithName("Collection");
  for (int i = 0; coll && i < coll->GetNumberOfNestedElements(); ++i) {
    vtkXMLDataElement* ds = coll->GetNestedElement(i);
    const char* t = ds->GetAttribute("timestep");
    const char* f = ds->GetAttribute("file");
    if (!t || !f) continue;
    out.push_back({std::stod(t), f});
  }
  root->Delete();
  if (out.empty()) throw std::runtime_error(file.string() + ": the collection lists no data sets");
  return out;
}

}  // namespace mpapic

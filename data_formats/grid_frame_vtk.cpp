#include <cmath>
#include <cstdint>
#include <fstream>
#include <iomanip>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkErrorCode.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkXMLImageDataReader.h>
#include <vtkXMLImageDataWriter.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLUtilities.h>

#include "data_formats/file_write.hpp"
#include "data_formats/grid_frame.hpp"
#include "data_formats/vtk_xml.hpp"

namespace mpapic {

namespace {
constexpr int max_xml_depth = 32;
}  // namespace

void require_shallow_xml(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot open");
  int depth = 0;
  for (char ch; in.get(ch);) {
    if (ch != '<' || !in.get(ch)) continue;
    const bool special = ch == '?' || ch == '!', closing = ch == '/';
    std::string name = special || closing ? "" : std::string(1, ch);
    bool name_done = special || closing;
    char last = ch;
    while (in.get(ch) && ch != '>') {
      if (ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r' || ch == '/') name_done = true;
      if (!name_done) name += ch;
      if (ch != ' ' && ch != '\t' && ch != '\n' && ch != '\r') last = ch;
    }
    if (special || last == '/') continue;  // declaration, comment, <Empty/>
    if (closing) {
      --depth;
    } else if (name == "AppendedData") {
      return;  // raw data follows
    } else if (++depth > max_xml_depth) {
      throw std::runtime_error(file.string() + ": XML nested more than " + std::to_string(max_xml_depth) +
                               " elements deep; expected a VTK file (4 deep)");
    }
  }
}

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
  write_through_temporary(file, [&](const std::filesystem::path& tmp) {
    vtkNew<vtkXMLImageDataWriter> writer;
    writer->SetFileName(tmp.c_str());
    writer->SetInputData(image);
    writer->SetDataModeToAppended();
    writer->SetCompressorTypeToZLib();
    writer->EncodeAppendedDataOff();
    // Write() can return 1 with the disk full: the error code says so.
    if (writer->Write() != 1 || writer->GetErrorCode() != vtkErrorCode::NoError)
      throw WriteError(file.string() + ": VTK could not write the file (" +
                       vtkErrorCode::GetStringFromErrorCode(writer->GetErrorCode()) + ")");
  });
}

namespace {

std::string attribute(const std::string& tag, const std::string& name) {
  const std::string key = " " + name + "=\"";
  const auto at = tag.find(key);
  if (at == std::string::npos) return "";
  const auto end = tag.find('"', at + key.size());
  return end == std::string::npos ? "" : tag.substr(at + key.size(), end - at - key.size());
}

// VTK reads as many values as the extent asks for and ignores the rest: a file whose
// appended arrays hold 4x the grid's data read as the first quarter. And it trusts the
// block headers: a corrupted count of blocks had it allocate and scan gigabytes (found by
// fuzzing). So before VTK reads: the extent is sane, each array's blocks hold exactly
// the bytes the extent needs, and their compressed sizes fit in the file.
void require_arrays_match_extent(const std::filesystem::path& file) {
  const std::uintmax_t file_size = std::filesystem::file_size(file);
  std::ifstream in(file, std::ios::binary);
  std::string head;
  for (char ch; head.size() < (1 << 20) && in.get(ch);) {
    head += ch;
    if (ch == '_' && head.find("<AppendedData") != std::string::npos) break;
  }
  const auto image_at = head.find("<ImageData");
  if (image_at == std::string::npos) throw std::runtime_error(file.string() + ": no ImageData element");
  std::istringstream extent(attribute(head.substr(image_at, head.find('>', image_at) - image_at), "WholeExtent"));
  std::uint64_t points = 1;
  for (int a = 0; a < 3; ++a) {
    long long lo = 0, hi = -1;
    if (!(extent >> lo >> hi) || hi < lo || hi - lo >= (1LL << 31))
      throw std::runtime_error(file.string() + ": ImageData WholeExtent: expected 6 integers lo <= hi");
    points *= std::uint64_t(hi - lo + 1);
    if (points > (1ULL << 31)) throw std::runtime_error(file.string() + ": ImageData WholeExtent: more than 2^31 points");
  }
  const auto appended = head.find("<AppendedData");
  if (appended == std::string::npos || attribute(head.substr(appended, 64), "encoding") != "raw") return;
  const std::streamoff base = static_cast<std::streamoff>(head.size());
  const auto root_at = head.find("<VTKFile");
  const std::string root = root_at == std::string::npos ? "" : head.substr(root_at, head.find('>', root_at) - root_at);
  const int word = attribute(root, "header_type") == "UInt64" ? 8 : 4;
  const bool compressed = !attribute(root, "compressor").empty();
  auto read_word = [&](std::uint64_t& v) {
    v = 0;
    unsigned char b[8] = {0};
    if (!in.read(reinterpret_cast<char*>(b), word)) return false;
    for (int k = word - 1; k >= 0; --k) v = (v << 8) | b[k];  // little-endian (what VTK writes here)
    return true;
  };
  for (std::size_t at = head.find("<DataArray"); at < appended; at = head.find("<DataArray", at + 1)) {
    const std::string tag = head.substr(at, head.find('>', at) - at);
    if (attribute(tag, "format") != "appended") continue;
    const std::string type = attribute(tag, "type"), comps = attribute(tag, "NumberOfComponents");
    const int size = type.ends_with("64") ? 8 : type.ends_with("32") ? 4 : type.ends_with("16") ? 2 : 1;
    const unsigned long n_comp = comps.empty() ? 1 : std::stoul(comps);
    if (n_comp < 1 || n_comp > 64)
      throw std::runtime_error(file.string() + ": array " + attribute(tag, "Name") + ": NumberOfComponents: expected 1 to 64");
    const std::uint64_t want = points * n_comp * size;
    std::uint64_t have = 0, blocks = 0, block = 0, last = 0;
    in.clear();
    in.seekg(base + static_cast<std::streamoff>(std::stoull(attribute(tag, "offset").empty() ? "0" : attribute(tag, "offset"))));
    bool ok = compressed ? read_word(blocks) && read_word(block) && read_word(last) : read_word(have);
    if (ok && compressed) {
      ok = blocks <= want + 1 && block <= want + (1 << 16) && last <= block;
      have = !ok ? 0 : blocks == 0 ? 0 : (blocks - 1) * block + (last ? last : block);
      std::uint64_t packed = 0, size_k = 0;
      for (std::uint64_t k = 0; ok && k < blocks; ++k) ok = read_word(size_k) && (packed += size_k) <= file_size;
    } else if (ok && have > file_size) {
      ok = false;
    }
    if (!ok || have != want)
      throw std::runtime_error(file.string() + ": array " + attribute(tag, "Name") + ": its data block " +
                               (ok ? "holds " + std::to_string(have) + " bytes" : std::string("header is corrupt")) +
                               "; the grid's extent (" + std::to_string(points) + " points) needs " +
                               std::to_string(want) + " bytes");
  }
}

}  // namespace

GridFrame read_vti(const std::filesystem::path& file) {
  if (!std::filesystem::is_regular_file(file)) throw std::runtime_error(file.string() + ": no such file");
  require_shallow_xml(file);
  try {
    require_arrays_match_extent(file);
  } catch (const std::logic_error&) {  // stoul on a garbled attribute
    throw std::runtime_error(file.string() + ": a DataArray attribute is not a number");
  }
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
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(f.origin[a]) || !std::isfinite(f.spacing[a]) || !(f.spacing[a] > 0))
      throw std::runtime_error(file.string() + ": Origin and Spacing: expected finite numbers, spacing > 0");
  vtkPointData* pd = image->GetPointData();
  for (int i = 0; i < pd->GetNumberOfArrays(); ++i) {
    vtkDataArray* arr = pd->GetArray(i);
    if (!arr || !arr->GetName()) continue;
    if (arr->GetNumberOfTuples() != image->GetNumberOfPoints())
      throw std::runtime_error(file.string() + ": array " + arr->GetName() + " holds " +
                               std::to_string(arr->GetNumberOfTuples()) + " values; expected one per point (" +
                               std::to_string(image->GetNumberOfPoints()) + ")");
    if (arr->GetNumberOfComponents() != 1 && arr->GetNumberOfComponents() != 3)
      throw std::runtime_error(file.string() + ": array " + arr->GetName() + ": expected 1 or 3 components, got " +
                               std::to_string(arr->GetNumberOfComponents()));
    FieldArray& a = f.add(arr->GetName(), arr->GetNumberOfComponents());
    for (vtkIdType p = 0; p < arr->GetNumberOfTuples(); ++p)
      for (int c = 0; c < a.components; ++c) a.values[p * a.components + c] = arr->GetComponent(p, c);
  }
  return f;
}

void write_pvd(const std::vector<PvdEntry>& entries, const std::filesystem::path& file) {
  std::ostringstream out;
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n";
  out << std::setprecision(17);
  for (auto& e : entries)
    out << "    <DataSet timestep=\"" << e.time << "\" group=\"\" part=\"0\" file=\"" << e.file.generic_string() << "\"/>\n";
  out << "  </Collection>\n</VTKFile>\n";
  write_text_file(file, out.str());
}

std::vector<PvdEntry> read_pvd(const std::filesystem::path& file) {
  if (!std::filesystem::is_regular_file(file)) throw std::runtime_error(file.string() + ": no such file");
  require_shallow_xml(file);
  struct Release {
    void operator()(vtkXMLDataElement* e) const { e->Delete(); }
  };
  const std::unique_ptr<vtkXMLDataElement, Release> root(vtkXMLUtilities::ReadElementFromFile(file.c_str()));
  if (!root) throw std::runtime_error(file.string() + ": not a readable .pvd (XML) file");
  std::vector<PvdEntry> out;
  vtkXMLDataElement* coll = root->FindNestedElementWithName("Collection");
  for (int i = 0; coll && i < coll->GetNumberOfNestedElements(); ++i) {
    vtkXMLDataElement* ds = coll->GetNestedElement(i);
    if (!ds->GetName() || std::string(ds->GetName()) != "DataSet") continue;
    const char* t = ds->GetAttribute("timestep");
    const char* f = ds->GetAttribute("file");
    if (!f || !*f)
      throw std::runtime_error(file.string() + ": DataSet " + std::to_string(i) + ": expected a file attribute");
    if (!t) t = "";
    double time = 0;
    std::size_t used = 0;
    try {
      time = std::stod(t, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || !std::isfinite(time))
      throw std::runtime_error(file.string() + ": DataSet " + std::to_string(i) + ": timestep: expected a finite number, got \"" +
                               t + "\"");
    out.push_back({time, f});
  }
  if (out.empty()) throw std::runtime_error(file.string() + ": the collection lists no data sets");
  return out;
}

}  // namespace mpapic

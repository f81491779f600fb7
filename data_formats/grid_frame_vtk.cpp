#include <algorithm>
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
#include <vtkXMLDataParser.h>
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

void write_vti(const GridFrame& frame, const std::filesystem::path& file, const VtiLayout& layout) {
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
    if (layout.appended) writer->SetDataModeToAppended();
    else writer->SetDataModeToBinary();
    if (layout.zlib) writer->SetCompressorTypeToZLib();
    else writer->SetCompressorTypeToNone();
    writer->SetEncodeAppendedData(layout.base64);
    // Write() can return 1 with the disk full: the error code says so.
    if (writer->Write() != 1 || writer->GetErrorCode() != vtkErrorCode::NoError)
      throw WriteError(file.string() + ": VTK could not write the file (" +
                       vtkErrorCode::GetStringFromErrorCode(writer->GetErrorCode()) + ")");
  });
}

namespace {

// One array's data block, byte by byte, as VTK will read it: raw bytes, or base64 text
// (leading whitespace skipped, then groups of 4 characters; '=' ends the unit).
class DataBlockBytes {
 public:
  DataBlockBytes(std::ifstream& in, std::streamoff at, bool base64, int word, bool big_endian)
      : in_(in), base64_(base64), word_(word), big_endian_(big_endian) {
    in_.clear();
    in_.seekg(at);
    if (base64_)
      while (in_.peek() == ' ' || in_.peek() == '\t' || in_.peek() == '\n' || in_.peek() == '\r') in_.get();
  }
  bool word(std::uint64_t& v) {
    v = 0;
    for (int k = 0; k < word_; ++k) {
      unsigned char b = 0;
      if (!byte(b)) return false;
      v = big_endian_ ? (v << 8) | b : v | (std::uint64_t(b) << (8 * k));
    }
    return true;
  }

 private:
  bool byte(unsigned char& b) {
    if (!base64_) {
      char c;
      if (!in_.get(c)) return false;
      b = static_cast<unsigned char>(c);
      return true;
    }
    if (next_ == count_ && !decode_group()) return false;
    b = group_[next_++];
    return true;
  }
  bool decode_group() {
    if (ended_) return false;
    char c[4];
    if (!in_.read(c, 4)) return false;
    unsigned v = 0;
    int n = 0;
    for (char ch : c) {
      const int d = ch >= 'A' && ch <= 'Z' ? ch - 'A' : ch >= 'a' && ch <= 'z' ? ch - 'a' + 26
                  : ch >= '0' && ch <= '9' ? ch - '0' + 52 : ch == '+' ? 62 : ch == '/' ? 63 : ch == '=' ? -2 : -1;
      if (d == -1 || (d >= 0 && ended_)) return false;
      if (d == -2) ended_ = true;
      else ++n;
      v = (v << 6) | unsigned(d < 0 ? 0 : d);
    }
    if (n < 2) return false;
    group_[0] = (v >> 16) & 255, group_[1] = (v >> 8) & 255, group_[2] = v & 255;
    next_ = 0, count_ = n - 1;
    return true;
  }
  std::ifstream& in_;
  bool base64_, ended_ = false;
  int word_;
  bool big_endian_;
  unsigned char group_[3] = {0, 0, 0};
  int next_ = 0, count_ = 0;
};

std::string name_of(vtkXMLDataElement* e) { return e && e->GetName() ? e->GetName() : ""; }
std::string attribute_of(vtkXMLDataElement* e, const char* key) {
  const char* v = e->GetAttribute(key);
  return v ? v : "";
}

// VTK reads as many values as the extent asks for and ignores the rest: a file whose
// appended arrays hold 4x the grid's data read as the first quarter. And it trusts the
// block headers: a corrupted count of blocks has it allocate gigabytes (found by fuzzing).
// So before VTK reads any array: every extent is sane, every array's blocks hold exactly
// the bytes its tuples need, and their compressed sizes fit in the file. The checks read
// the tags through VTK's own XML parse (`reader` after UpdateInformation), so they and
// VTK cannot disagree on an attribute, on quoting or on where the appended data start.
void require_arrays_match_extent(const std::filesystem::path& file, vtkXMLImageDataReader& reader) {
  const std::string where = file.string() + ": ";
  vtkXMLDataParser* parser = reader.GetXMLParser();
  vtkXMLDataElement* root = parser ? parser->GetRootElement() : nullptr;
  vtkXMLDataElement* image = root ? root->FindNestedElementWithName("ImageData") : nullptr;
  if (!image) throw std::runtime_error(where + "no ImageData element");
  auto extent_of = [&](vtkXMLDataElement* e, const char* key, long long* x) {
    if (e->GetVectorAttribute(key, 6, x) != 6)
      throw std::runtime_error(where + name_of(e) + " " + key + ": expected 6 integers lo hi lo hi lo hi");
    for (int a = 0; a < 3; ++a)
      if (x[2 * a + 1] < x[2 * a] || x[2 * a + 1] - x[2 * a] >= (1LL << 31))
        throw std::runtime_error(where + name_of(e) + " " + key + ": expected lo <= hi on every axis");
  };
  long long whole[6];
  extent_of(image, "WholeExtent", whole);
  auto extent_text = [](const long long* x) {
    std::string t;
    for (int k = 0; k < 6; ++k) t += (k ? " " : "") + std::to_string(x[k]);
    return t;
  };

  const std::uintmax_t file_size = std::filesystem::file_size(file);
  const std::string header_type = attribute_of(root, "header_type");
  if (!header_type.empty() && header_type != "UInt32" && header_type != "UInt64")
    throw std::runtime_error(where + "VTKFile header_type: expected UInt32 or UInt64, got \"" + header_type + "\"");
  const int word = header_type == "UInt64" ? 8 : 4;
  const bool big_endian = attribute_of(root, "byte_order") == "BigEndian";
  const bool compressed = parser->GetCompressor() != nullptr || !attribute_of(root, "compressor").empty();
  vtkXMLDataElement* appended = root->FindNestedElementWithName("AppendedData");
  const std::string encoding = appended ? attribute_of(appended, "encoding") : "";
  if (appended && encoding != "raw" && encoding != "base64")
    throw std::runtime_error(where + "AppendedData encoding: expected raw or base64, got \"" + encoding + "\"");
  std::ifstream in(file, std::ios::binary);
  if (appended) {
    // VTK takes the first non-space character after the tag to be the '_' and starts after it.
    in.seekg(parser->GetAppendedDataPosition() - 1);
    if (in.get() != '_') throw std::runtime_error(where + "AppendedData: expected '_' before the data");
  }

  // One array: its tuples' bytes against what its block header says it holds.
  auto check_array = [&](vtkXMLDataElement* da, std::uint64_t tuples) {
    const std::string array = "array \"" + attribute_of(da, "Name") + "\": ";
    int type = 0, components = 1;
    if (!da->GetWordTypeAttribute("type", type) || vtkAbstractArray::GetDataTypeSize(type) < 1 || type == VTK_STRING)
      throw std::runtime_error(where + array + "type: expected a numeric type such as Float64");
    if (da->GetAttribute("NumberOfComponents") &&
        (!da->GetScalarAttribute("NumberOfComponents", components) || components < 1 || components > 64))
      throw std::runtime_error(where + array + "NumberOfComponents: expected 1 to 64");
    const std::string format = attribute_of(da, "format");
    if (format == "ascii") return;  // VTK parses numbers into the array the extent sized
    if (format != "binary" && format != "appended")
      throw std::runtime_error(where + array + "format: expected ascii, binary or appended, got \"" + format + "\"");
    std::streamoff at = 0;
    if (format == "appended") {
      long long offset = -1;
      if (!appended) throw std::runtime_error(where + array + "format appended, but the file has no AppendedData");
      if (!da->GetScalarAttribute("offset", offset) || offset < 0 || std::uintmax_t(offset) >= file_size)
        throw std::runtime_error(where + array + "offset: expected a position inside the appended data");
      at = static_cast<std::streamoff>(parser->GetAppendedDataPosition() + offset);
    } else {
      // VTK's inline data start after the tag's first '>' (and the spaces DataBlockBytes skips).
      in.clear();
      in.seekg(static_cast<std::streamoff>(da->GetXMLByteIndex()));
      for (int c; (c = in.get()) != EOF && c != '>';) {
      }
      at = in.tellg();
      if (at < 0) throw std::runtime_error(where + array + "format binary, but the file ends in its tag");
    }
    const std::uint64_t want = tuples * std::uint64_t(components) * std::uint64_t(vtkAbstractArray::GetDataTypeSize(type));
    DataBlockBytes bytes(in, at, format == "binary" || encoding == "base64", word, big_endian);
    std::uint64_t have = 0, blocks = 0, block = 0, last = 0;
    bool ok = compressed ? bytes.word(blocks) && bytes.word(block) && bytes.word(last) : bytes.word(have);
    if (ok && compressed) {
      ok = blocks <= want + 1 && blocks <= file_size && block <= want + (1 << 16) && last <= block;
      have = !ok ? 0 : blocks == 0 ? 0 : (blocks - 1) * block + (last ? last : block);
      std::uint64_t packed = 0, size_k = 0;
      for (std::uint64_t k = 0; ok && k < blocks; ++k) ok = bytes.word(size_k) && (packed += size_k) <= file_size;
    } else if (ok && have > file_size) {
      ok = false;
    }
    if (!ok || have != want)
      throw std::runtime_error(where + array + "its data block " +
                               (ok ? "holds " + std::to_string(have) + " bytes" : std::string("header is corrupt")) +
                               "; its " + std::to_string(tuples) + " tuples need " + std::to_string(want) + " bytes");
  };
  auto check_arrays_in = [&](vtkXMLDataElement* group, std::uint64_t tuples) {
    for (int i = 0; group && i < group->GetNumberOfNestedElements(); ++i) {
      vtkXMLDataElement* da = group->GetNestedElement(i);
      if (name_of(da) != "DataArray" && name_of(da) != "Array") continue;
      std::uint64_t n = tuples;
      if (tuples == 0 && (!da->GetScalarAttribute("NumberOfTuples", n) || n > file_size))
        throw std::runtime_error(where + "field array \"" + attribute_of(da, "Name") +
                                 "\" NumberOfTuples: expected a count the file can hold");
      check_array(da, n);
    }
  };
  check_arrays_in(image->FindNestedElementWithName("FieldData"), 0);
  // One Piece over the whole extent, as a serial writer (ours, ParaView's) makes: points a
  // smaller piece leaves out would read as zeros, and VTK 9.1 leaks the arrays of such a
  // piece when its data fail to decode. A partitioned data set is a .pvti, not one .vti.
  int pieces = 0;
  for (int i = 0; i < image->GetNumberOfNestedElements(); ++i) pieces += name_of(image->GetNestedElement(i)) == "Piece";
  if (pieces != 1)
    throw std::runtime_error(where + "ImageData: expected one Piece, found " + std::to_string(pieces));
  vtkXMLDataElement* piece = image->FindNestedElementWithName("Piece");
  long long x[6];
  extent_of(piece, "Extent", x);
  if (!std::equal(x, x + 6, whole))
    throw std::runtime_error(where + "Piece Extent: expected equal to the WholeExtent (" + extent_text(whole) + "), got " +
                             extent_text(x));
  std::uint64_t points = 1, cells = 1;
  for (int a = 0; a < 3; ++a) {
    points *= std::uint64_t(x[2 * a + 1] - x[2 * a] + 1);
    cells *= std::uint64_t(std::max(x[2 * a + 1] - x[2 * a], 1LL));
    if (points > (1ULL << 31)) throw std::runtime_error(where + "Piece Extent: more than 2^31 points");
  }
  check_arrays_in(piece->FindNestedElementWithName("PointData"), points);
  check_arrays_in(piece->FindNestedElementWithName("CellData"), cells);
  check_arrays_in(piece->FindNestedElementWithName("FieldData"), 0);
}

}  // namespace

GridFrame read_vti(const std::filesystem::path& file) {
  if (!std::filesystem::is_regular_file(file)) throw std::runtime_error(file.string() + ": no such file");
  require_shallow_xml(file);
  vtkNew<vtkXMLImageDataReader> reader;
  reader->SetFileName(file.c_str());
  reader->UpdateInformation();  // parses the tags only; the arrays are read by Update
  require_arrays_match_extent(file, *reader);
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

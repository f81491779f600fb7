// HDF5 (C API) checkpoints and field frames; XDMF sidecar written as text, read back with
// VTK's XML parser. Layout in checkpoint.md.
#include "data_formats/checkpoint.hpp"

#include "data_formats/file_write.hpp"

#include <hdf5.h>
#include <vtkNew.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <utility>

namespace mpapic {
namespace {

namespace fs = std::filesystem;

constexpr const char* checkpoint_format = "mpapic checkpoint";
constexpr const char* frames_format = "mpapic frames";
constexpr std::int64_t format_version = 1;

[[noreturn]] void fail(const fs::path& file, const std::string& what) {
  throw std::runtime_error(file.string() + ": " + what);
}

// Owns one HDF5 identifier.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, -1)), close_(o.close_) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle& operator=(Handle&&) = delete;
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  hid_t get() const { return id_; }
  hid_t release() { return std::exchange(id_, -1); }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

// HDF5 prints its error stack to stderr by default; we turn failures into exceptions instead.
class QuietHdf5Errors {
 public:
  QuietHdf5Errors() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5Errors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

void check_name(const fs::path& file, const std::string& name) {
  if (name.empty()) fail(file, "empty name");
  std::size_t start = 0;
  while (true) {
    const std::size_t slash = name.find('/', start);
    const std::string part = name.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    if (part.empty() || part == "." || part == "..")
      fail(file, "name '" + name + "' must be '/'-separated non-empty parts other than '.' and '..'");
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
}

// ---- attributes on objects ---------------------------------------------------------------

void write_string_attribute(hid_t obj, const char* name, const std::string& value) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), std::max<std::size_t>(1, value.size()));
  H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(H5Acreate2(obj, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  std::string buffer = value;
  buffer.resize(std::max<std::size_t>(1, value.size()), '\0');
  H5Awrite(attr.get(), type.get(), buffer.data());
}

bool read_string_attribute(hid_t obj, const char* name, std::string& value) {
  if (H5Aexists(obj, name) <= 0) return false;
  Handle attr(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  Handle type(H5Aget_type(attr.get()), H5Tclose);
  if (!attr.valid() || H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) > 0) return false;
  std::string buffer(H5Tget_size(type.get()), '\0');
  Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(mem.get(), buffer.size());
  H5Tset_strpad(mem.get(), H5T_STR_NULLPAD);
  if (H5Aread(attr.get(), mem.get(), buffer.data()) < 0) return false;
  value = buffer.substr(0, buffer.find('\0'));
  return true;
}

template <class T>
void write_numeric_attribute(hid_t obj, const char* name, hid_t file_type, hid_t mem_type, const T* v, hsize_t n) {
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle attr(H5Acreate2(obj, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  H5Awrite(attr.get(), mem_type, v);
}

template <class T>
bool read_numeric_attribute(hid_t obj, const char* name, hid_t mem_type, T* v, hsize_t n) {
  if (H5Aexists(obj, name) <= 0) return false;
  Handle attr(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  Handle space(H5Aget_space(attr.get()), H5Sclose);
  if (!attr.valid() || H5Sget_simple_extent_npoints(space.get()) != static_cast<hssize_t>(n)) return false;
  return H5Aread(attr.get(), mem_type, v) >= 0;
}

// ---- datasets ----------------------------------------------------------------------------

void write_dataset(const fs::path& file, hid_t loc, const std::string& path, hid_t file_type, hid_t mem_type,
                   const void* data, const std::vector<hsize_t>& dims) {
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  Handle set(H5Dcreate2(loc, path.c_str(), file_type, space.get(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
  if (!set.valid())
    fail(file, "cannot create dataset '" + path + "' (is the name also the prefix of another name?)");
  hsize_t count = 1;
  for (hsize_t d : dims) count *= d;
  if (count > 0 && H5Dwrite(set.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    fail(file, "cannot write dataset '" + path + "'");
}

// Reads a dataset of the expected class into out (sized by the dataset), dims returned.
template <class T>
std::vector<hsize_t> read_dataset(const fs::path& file, hid_t set, const std::string& path, H5T_class_t cls,
                                  hid_t mem_type, std::vector<T>& out) {
  Handle type(H5Dget_type(set), H5Tclose);
  if (!type.valid() || H5Tget_class(type.get()) != cls || H5Tget_size(type.get()) != sizeof(T))
    fail(file, "dataset '" + path + "' has the wrong type (expected " +
                   (cls == H5T_FLOAT ? std::string("64-bit float") : std::string("64-bit integer")) + ")");
  Handle space(H5Dget_space(set), H5Sclose);
  const int rank = space.valid() ? H5Sget_simple_extent_ndims(space.get()) : -1;
  if (rank < 0) fail(file, "cannot read the shape of dataset '" + path + "' (file truncated or corrupt?)");
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  hsize_t count = 1;
  for (hsize_t d : dims) count *= d;
  out.resize(count);
  if (count > 0 && H5Dread(set, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    fail(file, "cannot read dataset '" + path + "' (file truncated or corrupt?)");
  return dims;
}

// Calls f(relative path, dataset id) for every dataset below group g, depth first.
template <class F>
void visit_datasets(const fs::path& file, hid_t g, const std::string& prefix, F&& f) {
  H5G_info_t info;
  if (H5Gget_info(g, &info) < 0) fail(file, "cannot list group '" + prefix + "' (file truncated or corrupt?)");
  for (hsize_t k = 0; k < info.nlinks; ++k) {
    const ssize_t len = H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, k, nullptr, 0, H5P_DEFAULT);
    if (len < 0) fail(file, "cannot list group '" + prefix + "' (file truncated or corrupt?)");
    std::string name(static_cast<std::size_t>(len) + 1, '\0');
    H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, k, name.data(), name.size(), H5P_DEFAULT);
    name.resize(static_cast<std::size_t>(len));
    const std::string path = prefix.empty() ? name : prefix + "/" + name;
    Handle obj(H5Oopen(g, name.c_str(), H5P_DEFAULT), H5Oclose);
    if (!obj.valid()) fail(file, "cannot open '" + path + "' (file truncated or corrupt?)");
    const H5I_type_t type = H5Iget_type(obj.get());
    if (type == H5I_GROUP) visit_datasets(file, obj.get(), path, f);
    else if (type == H5I_DATASET) f(path, obj.get());
  }
}

Handle open_existing(const fs::path& file, unsigned flags) {
  std::error_code ec;
  if (!fs::exists(file, ec)) fail(file, "file does not exist");
  if (H5Fis_hdf5(file.c_str()) <= 0) fail(file, "not an HDF5 file (truncated or corrupt?)");
  Handle f(H5Fopen(file.c_str(), flags, H5P_DEFAULT), H5Fclose);
  if (!f.valid()) fail(file, "cannot open the HDF5 file (truncated or corrupt?)");
  return f;
}

void check_format(const fs::path& file, hid_t f, const char* expected) {
  std::string format;
  std::int64_t version = 0;
  if (!read_string_attribute(f, "format", format) || format != expected)
    fail(file, std::string("not an ") + expected + " file (attribute 'format' missing or different)");
  if (!read_numeric_attribute(f, "format_version", H5T_NATIVE_INT64, &version, 1) || version != format_version)
    fail(file, "unsupported format_version (expected " + std::to_string(format_version) + ")");
}

void write_format(hid_t f, const char* format) {
  write_string_attribute(f, "format", format);
  write_numeric_attribute(f, "format_version", H5T_STD_I64LE, H5T_NATIVE_INT64, &format_version, 1);
}

}  // namespace

// ---- checkpoints ---------------------------------------------------------------------------

void write_checkpoint(const Checkpoint& c, const fs::path& file) {
  QuietHdf5Errors quiet;
  for (const auto& [name, v] : c.arrays) check_name(file, name);
  for (const auto& [name, v] : c.integers) check_name(file, name);
  for (const auto& [name, v] : c.attributes) check_name(file, name);
  // Through a temporary (synced, then renamed): a failed or killed write leaves neither a
  // partial file nor the old checkpoint damaged.
  write_through_temporary(file, [&](const fs::path& tmp) {
    Handle f(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    if (!f.valid()) fail(file, "cannot create " + tmp.string());
    write_format(f.get(), checkpoint_format);
    for (const auto& [name, v] : c.arrays)
      write_dataset(file, f.get(), "arrays/" + name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, v.data(), {v.size()});
    for (const auto& [name, v] : c.integers)
      write_dataset(file, f.get(), "integers/" + name, H5T_STD_I64LE, H5T_NATIVE_INT64, v.data(), {v.size()});
    for (const auto& [name, s] : c.attributes) {
      // Bytes, not a C string: any content (also '\0') comes back exactly.
      write_dataset(file, f.get(), "attributes/" + name, H5T_STD_U8LE, H5T_NATIVE_UCHAR, s.data(), {s.size()});
    }
    if (H5Fflush(f.get(), H5F_SCOPE_GLOBAL) < 0) fail(file, "cannot flush " + tmp.string());
    if (H5Fclose(f.release()) < 0) fail(file, "cannot close " + tmp.string());
  });
}

Checkpoint read_checkpoint(const fs::path& file) {
  QuietHdf5Errors quiet;
  Handle f = open_existing(file, H5F_ACC_RDONLY);
  check_format(file, f.get(), checkpoint_format);
  Checkpoint c;
  auto group = [&](const char* name, auto&& on_dataset) {
    if (H5Lexists(f.get(), name, H5P_DEFAULT) <= 0) return;
    Handle g(H5Gopen2(f.get(), name, H5P_DEFAULT), H5Gclose);
    if (!g.valid()) fail(file, std::string("cannot open group '") + name + "' (file truncated or corrupt?)");
    visit_datasets(file, g.get(), "", on_dataset);
  };
  group("arrays", [&](const std::string& path, hid_t set) {
    const auto dims = read_dataset(file, set, "arrays/" + path, H5T_FLOAT, H5T_NATIVE_DOUBLE, c.arrays[path]);
    if (dims.size() != 1) fail(file, "dataset 'arrays/" + path + "' is not one-dimensional");
  });
  group("integers", [&](const std::string& path, hid_t set) {
    const auto dims = read_dataset(file, set, "integers/" + path, H5T_INTEGER, H5T_NATIVE_INT64, c.integers[path]);
    if (dims.size() != 1) fail(file, "dataset 'integers/" + path + "' is not one-dimensional");
  });
  group("attributes", [&](const std::string& path, hid_t set) {
    std::vector<unsigned char> bytes;
    read_dataset(file, set, "attributes/" + path, H5T_INTEGER, H5T_NATIVE_UCHAR, bytes);
    c.attributes[path] = std::string(bytes.begin(), bytes.end());
  });
  return c;
}

// ---- field frames + XDMF -----------------------------------------------------------------

namespace {

struct FrameInfo {
  std::string name;   // "00000"
  std::string group;  // "/frames/00000"
  double time = 0;
  std::int64_t dim = 2;
  std::array<std::int64_t, 3> cells{};
  std::array<double, 3> origin{}, spacing{};
  std::vector<std::pair<std::string, int>> arrays;  // name, components
};

std::string xdmf_text(const std::vector<FrameInfo>& frames, const std::string& h5_ref) {
  std::ostringstream x;
  x.precision(17);
  x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
    << "  <Grid Name=\"frames\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const FrameInfo& f : frames) {
    // XDMF orders dimensions slowest first: z y x.
    const std::string dims = std::to_string(f.cells[2]) + " " + std::to_string(f.cells[1]) + " " + std::to_string(f.cells[0]);
    x << "   <Grid Name=\"frame_" << f.name << "\" GridType=\"Uniform\">\n"
      << "    <Time Value=\"" << f.time << "\"/>\n"
      << "    <Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"" << dims << "\"/>\n"
      << "    <Geometry GeometryType=\"ORIGIN_DXDYDZ\">\n"
      << "     <DataItem Name=\"Origin\" Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">"
      << f.origin[2] << " " << f.origin[1] << " " << f.origin[0] << "</DataItem>\n"
      << "     <DataItem Name=\"Spacing\" Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">"
      << f.spacing[2] << " " << f.spacing[1] << " " << f.spacing[0] << "</DataItem>\n"
      << "    </Geometry>\n";
    for (const auto& [name, comps] : f.arrays) {
      x << "    <Attribute Name=\"" << name << "\" AttributeType=\"" << (comps == 1 ? "Scalar" : "Vector")
        << "\" Center=\"Node\">\n"
        << "     <DataItem Dimensions=\"" << dims;
      if (comps > 1) x << ' ' << comps;
      x << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5_ref << ":" << f.group << "/" << name
        << "</DataItem>\n    </Attribute>\n";
    }
    x << "   </Grid>\n";
  }
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  return x.str();
}

std::vector<FrameInfo> list_frames(const fs::path& file, hid_t f) {
  std::vector<FrameInfo> frames;
  if (H5Lexists(f, "frames", H5P_DEFAULT) <= 0) return frames;
  Handle g(H5Gopen2(f, "frames", H5P_DEFAULT), H5Gclose);
  H5G_info_t info;
  if (!g.valid() || H5Gget_info(g.get(), &info) < 0) fail(file, "cannot list /frames (file truncated or corrupt?)");
  for (hsize_t k = 0; k < info.nlinks; ++k) {
    char name[64] = {};
    H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, k, name, sizeof name, H5P_DEFAULT);
    FrameInfo fi;
    fi.name = name;
    fi.group = "/frames/" + fi.name;
    Handle fg(H5Gopen2(g.get(), name, H5P_DEFAULT), H5Gclose);
    if (!fg.valid() || !read_numeric_attribute(fg.get(), "time", H5T_NATIVE_DOUBLE, &fi.time, 1) ||
        !read_numeric_attribute(fg.get(), "dim", H5T_NATIVE_INT64, &fi.dim, 1) ||
        !read_numeric_attribute(fg.get(), "cells", H5T_NATIVE_INT64, fi.cells.data(), 3) ||
        !read_numeric_attribute(fg.get(), "origin", H5T_NATIVE_DOUBLE, fi.origin.data(), 3) ||
        !read_numeric_attribute(fg.get(), "spacing", H5T_NATIVE_DOUBLE, fi.spacing.data(), 3))
      fail(file, "frame group " + fi.group + " lacks its attributes (time, dim, cells, origin, spacing)");
    visit_datasets(file, fg.get(), "", [&](const std::string& path, hid_t set) {
      Handle space(H5Dget_space(set), H5Sclose);
      const int rank = H5Sget_simple_extent_ndims(space.get());
      std::array<hsize_t, 4> dims{1, 1, 1, 1};
      if (rank == 3 || rank == 4) H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
      else fail(file, "dataset " + fi.group + "/" + path + " is not a 3D or 4D array");
      fi.arrays.emplace_back(path, rank == 3 ? 1 : static_cast<int>(dims[3]));
    });
    frames.push_back(std::move(fi));
  }
  return frames;
}

std::string h5_reference(const fs::path& h5_file, const fs::path& xdmf_file) {
  std::error_code ec;
  const fs::path base = fs::absolute(xdmf_file, ec).parent_path();
  const fs::path rel = fs::relative(fs::absolute(h5_file, ec), base, ec);
  return ec || rel.empty() ? fs::absolute(h5_file).string() : rel.string();
}

}  // namespace

void write_hdf5_frame(const GridFrame& frame, const fs::path& h5_file, const fs::path& xdmf_file) {
  QuietHdf5Errors quiet;
  const std::size_t points = frame.point_count();
  for (const FieldArray& a : frame.arrays) {
    if (a.name.empty() || a.name.find('/') != std::string::npos || a.name.find('<') != std::string::npos ||
        a.name.find('&') != std::string::npos || a.name.find('"') != std::string::npos)
      fail(h5_file, "array name '" + a.name + "' must be non-empty without '/', '<', '&' or '\"'");
    if (a.components < 1 || a.values.size() != points * static_cast<std::size_t>(a.components))
      fail(h5_file, "array '" + a.name + "' has " + std::to_string(a.values.size()) + " values, expected " +
                        std::to_string(points) + " x " + std::to_string(a.components));
  }
  std::error_code ec;
  const bool append = fs::exists(h5_file, ec);
  Handle f(append ? H5Fopen(h5_file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)
                  : H5Fcreate(h5_file.c_str(), H5F_ACC_EXCL, H5P_DEFAULT, H5P_DEFAULT),
           H5Fclose);
  if (!f.valid()) fail(h5_file, append ? "cannot open the existing frame file for appending" : "cannot create the frame file");
  if (append) check_format(h5_file, f.get(), frames_format);
  else write_format(f.get(), frames_format);

  char name[32];
  std::snprintf(name, sizeof name, "frames/%05zu", list_frames(h5_file, f.get()).size());
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  Handle g(H5Gcreate2(f.get(), name, lcpl.get(), H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  if (!g.valid()) fail(h5_file, std::string("cannot create group ") + name);
  const std::int64_t dim = frame.dim;
  const std::array<std::int64_t, 3> cells{frame.cells[0], frame.cells[1], frame.cells[2]};
  write_numeric_attribute(g.get(), "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &frame.time, 1);
  write_numeric_attribute(g.get(), "dim", H5T_STD_I64LE, H5T_NATIVE_INT64, &dim, 1);
  write_numeric_attribute(g.get(), "cells", H5T_STD_I64LE, H5T_NATIVE_INT64, cells.data(), 3);
  write_numeric_attribute(g.get(), "origin", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, frame.origin.data(), 3);
  write_numeric_attribute(g.get(), "spacing", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, frame.spacing.data(), 3);
  for (const FieldArray& a : frame.arrays) {
    std::vector<hsize_t> dims{static_cast<hsize_t>(frame.cells[2]), static_cast<hsize_t>(frame.cells[1]),
                              static_cast<hsize_t>(frame.cells[0])};
    if (a.components > 1) dims.push_back(static_cast<hsize_t>(a.components));
    write_dataset(h5_file, g.get(), a.name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, a.values.data(), dims);
  }
  if (H5Fflush(f.get(), H5F_SCOPE_GLOBAL) < 0) fail(h5_file, "cannot flush");

  const std::string text = xdmf_text(list_frames(h5_file, f.get()), h5_reference(h5_file, xdmf_file));
  write_text_file(xdmf_file, text);
}

namespace {

vtkXMLDataElement* child(vtkXMLDataElement* e, const char* name) {
  for (int i = 0; i < e->GetNumberOfNestedElements(); ++i)
    if (std::string(e->GetNestedElement(i)->GetName()) == name) return e->GetNestedElement(i);
  return nullptr;
}

std::vector<double> numbers(const char* text) {
  std::vector<double> v;
  std::istringstream in(text ? text : "");
  double x;
  while (in >> x) v.push_back(x);
  return v;
}

std::string trimmed(const char* text) {
  std::string s = text ? text : "";
  const auto b = s.find_first_not_of(" \t\r\n"), e = s.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

}  // namespace

std::vector<GridFrame> read_hdf5_frames(const fs::path& xdmf_file) {
  QuietHdf5Errors quiet;
  std::error_code ec;
  if (!fs::exists(xdmf_file, ec)) fail(xdmf_file, "file does not exist");
  vtkNew<vtkXMLDataParser> parser;
  parser->SetFileName(xdmf_file.c_str());
  if (!parser->Parse()) fail(xdmf_file, "not well-formed XML");
  vtkXMLDataElement* root = parser->GetRootElement();
  if (!root || std::string(root->GetName()) != "Xdmf") fail(xdmf_file, "root element is not <Xdmf>");
  vtkXMLDataElement* domain = child(root, "Domain");
  vtkXMLDataElement* collection = domain ? child(domain, "Grid") : nullptr;
  if (!collection) fail(xdmf_file, "no <Domain><Grid> collection");
  std::vector<GridFrame> frames;
  for (int g = 0; g < collection->GetNumberOfNestedElements(); ++g) {
    vtkXMLDataElement* grid = collection->GetNestedElement(g);
    if (std::string(grid->GetName()) != "Grid") continue;
    const std::string where = std::string("grid '") + (grid->GetAttribute("Name") ? grid->GetAttribute("Name") : "?") + "'";
    vtkXMLDataElement* time = child(grid, "Time");
    vtkXMLDataElement* topo = child(grid, "Topology");
    vtkXMLDataElement* geo = child(grid, "Geometry");
    if (!time || !topo || !geo || geo->GetNumberOfNestedElements() != 2)
      fail(xdmf_file, where + " lacks Time, Topology or Geometry (origin, spacing)");
    GridFrame frame;
    frame.time = numbers(time->GetAttribute("Value")).at(0);
    const std::vector<double> dims = numbers(topo->GetAttribute("Dimensions"));
    const std::vector<double> origin = numbers(geo->GetNestedElement(0)->GetCharacterData());
    const std::vector<double> spacing = numbers(geo->GetNestedElement(1)->GetCharacterData());
    if (dims.size() != 3 || origin.size() != 3 || spacing.size() != 3)
      fail(xdmf_file, where + ": Dimensions, Origin and Spacing need 3 numbers each");
    for (int a = 0; a < 3; ++a) {
      frame.cells[a] = static_cast<int>(dims[2 - a]);
      frame.origin[a] = origin[2 - a];
      frame.spacing[a] = spacing[2 - a];
    }
    frame.dim = frame.cells[2] == 1 ? 2 : 3;
    for (int i = 0; i < grid->GetNumberOfNestedElements(); ++i) {
      vtkXMLDataElement* attr = grid->GetNestedElement(i);
      if (std::string(attr->GetName()) != "Attribute") continue;
      vtkXMLDataElement* item = child(attr, "DataItem");
      const std::string ref = item ? trimmed(item->GetCharacterData()) : std::string();
      const auto colon = ref.rfind(':');
      if (!attr->GetAttribute("Name") || colon == std::string::npos)
        fail(xdmf_file, where + ": attribute without a name or an HDF reference 'file:/path'");
      fs::path h5 = ref.substr(0, colon);
      if (h5.is_relative()) h5 = xdmf_file.parent_path() / h5;
      const std::string dataset = ref.substr(colon + 1);
      Handle f = open_existing(h5, H5F_ACC_RDONLY);
      Handle set(H5Dopen2(f.get(), dataset.c_str(), H5P_DEFAULT), H5Dclose);
      if (!set.valid()) fail(h5, "no dataset '" + dataset + "' (named by " + xdmf_file.string() + ")");
      const std::vector<double> item_dims = numbers(item->GetAttribute("Dimensions"));
      FieldArray& a = frame.add(attr->GetAttribute("Name"), item_dims.size() == 4 ? static_cast<int>(item_dims[3]) : 1);
      const auto stored = read_dataset(h5, set.get(), dataset, H5T_FLOAT, H5T_NATIVE_DOUBLE, a.values);
      if (std::vector<double>(stored.begin(), stored.end()) != item_dims)
        fail(xdmf_file, where + ": Dimensions of '" + a.name + "' differ from the dataset's");
      // The frame's own dimension is stored next to the data.
      std::int64_t dim = frame.dim;
      Handle fg(H5Gopen2(f.get(), dataset.substr(0, dataset.rfind('/')).c_str(), H5P_DEFAULT), H5Gclose);
      if (fg.valid() && read_numeric_attribute(fg.get(), "dim", H5T_NATIVE_INT64, &dim, 1)) frame.dim = static_cast<int>(dim);
    }
    frames.push_back(std::move(frame));
  }
  return frames;
}

}  // namespace mpapic

#pragma once
// A frame of fields sampled at the cell centres of a uniform grid: the neutral type the
// solver writes, the readers return and the comparison works on. No VTK types here.

#include <array>
#include <deque>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace mpapic {

struct FieldArray {
  std::string name;
  int components = 1;          // 1 (scalar) or 3 (vector; z is 0 in 2D)
  std::vector<double> values;  // point-major: values[point * components + c], x fastest
};

struct GridFrame {
  int dim = 2;
  std::array<int, 3> cells{1, 1, 1};         // points per axis (= cells of the case grid)
  std::array<double, 3> origin{0, 0, 0};     // the first cell centre
  std::array<double, 3> spacing{1, 1, 1};
  double time = 0.0;
  // A deque: add() appends, and appending to a deque never moves its elements, so the
  // reference add() returns stays valid while more arrays are added (a vector's would not).
  std::deque<FieldArray> arrays;

  std::size_t point_count() const { return std::size_t(cells[0]) * cells[1] * cells[2]; }
  const FieldArray* find(const std::string& name) const;
  FieldArray& add(const std::string& name, int components);  // zero-filled; valid as long as the frame
};

// How the arrays are laid out in a .vti (VTK's data modes); the default is what mpapic
// writes, the others are what ParaView can write and read_vti must read.
struct VtiLayout {
  bool appended = true;  // false: inline base64 ("binary") in each DataArray
  bool base64 = false;   // appended data base64-encoded instead of raw
  bool zlib = true;      // zlib-compressed blocks
};

// VTK XML ImageData, binary appended with zlib compression; ParaView opens it as it is.
void write_vti(const GridFrame& frame, const std::filesystem::path& file, const VtiLayout& layout = {});
GridFrame read_vti(const std::filesystem::path& file);

// A ParaView collection (.pvd) listing frames with their times.
struct PvdEntry {
  double time;
  std::filesystem::path file;  // relative to the .pvd
};
void write_pvd(const std::vector<PvdEntry>& entries, const std::filesystem::path& file);
std::vector<PvdEntry> read_pvd(const std::filesystem::path& file);

}  // namespace mpapic

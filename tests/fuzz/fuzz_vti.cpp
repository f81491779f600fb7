// read_vti on arbitrary bytes: a frame whose arrays hold one value per point, or an error.
#include <cstdint>
#include <stdexcept>

#include "data_formats/grid_frame.hpp"
#include "fuzz_input_file.hpp"

#include <vtkObject.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool quiet = (vtkObject::GlobalWarningDisplayOff(), true);  // VTK's messages: slow, not ours
  (void)quiet;
  const mpapic::fuzz::InputFile f(data, size, ".vti");
  try {
    const mpapic::GridFrame g = mpapic::read_vti(f.path());
    for (const auto& a : g.arrays)
      if (a.values.size() != g.point_count() * a.components) __builtin_trap();
  } catch (const std::runtime_error&) {
  }
  return 0;
}

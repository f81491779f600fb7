// read_pvd on arbitrary bytes: a list of finite times or a runtime_error naming the file.
#include <cstdint>
#include <stdexcept>

#include "data_formats/grid_frame.hpp"
#include "fuzz_input_file.hpp"

#include <vtkObject.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool quiet = (vtkObject::GlobalWarningDisplayOff(), true);  // VTK's messages: slow, not ours
  (void)quiet;
  const mpapic::fuzz::InputFile f(data, size, ".pvd");
  try {
    for (const auto& e : mpapic::read_pvd(f.path()))
      if (!(e.time == e.time)) __builtin_trap();  // a NaN time got through
  } catch (const std::runtime_error&) {
  }
  return 0;
}

// check's reference reader on arbitrary bytes: a reference or a ReferenceError naming the file.
#include <cstdint>

#include "data_formats/reference.hpp"
#include "fuzz_input_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const mpapic::fuzz::InputFile f(data, size, ".json");
  try {
    mpapic::read_reference(f.path());
  } catch (const mpapic::ReferenceError&) {
  }
  return 0;
}

// The case-file reader on arbitrary text: it accepts a case or throws CaseError, nothing else
// (no other exception, no crash, no sanitizer report).
#include <cstdint>
#include <string>

#include "data_formats/case_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    mpapic::parse_case(text, "fuzz.toml");
  } catch (const mpapic::CaseError&) {
  }
  return 0;
}

// The --set parser: each input line is one "key=value" applied to a valid case (the shipped
// taylor_green_2d); the result is a case or a CaseError.
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "data_formats/case_file.hpp"

namespace {
const std::string& base_case() {
  static const std::string text = [] {
    std::ifstream in(MPAPIC_SOURCE_DIR "/cases/taylor_green_2d.toml");
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }();
  return text;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> sets;
  std::stringstream in(std::string(reinterpret_cast<const char*>(data), size));
  for (std::string line; std::getline(in, line) && sets.size() < 8;) sets.push_back(line);
  try {
    mpapic::parse_case(base_case(), "taylor_green_2d.toml", sets);
  } catch (const mpapic::CaseError&) {
  }
  return 0;
}

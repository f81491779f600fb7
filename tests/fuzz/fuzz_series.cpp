// foamToVTK's .vtm.series (JSON) reader: the entries or an error naming the file.
#include <cstdint>
#include <filesystem>
#include <stdexcept>

#include "data_formats/foam_vtk.hpp"
#include "fuzz_input_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / "mpapic_fuzz_series";
    fs::create_directories(d);
    return d;
  }();
  const fs::path file = dir / "case.vtm.series";
  {
    std::FILE* f = std::fopen(file.c_str(), "wb");
    if (!f) return 0;
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  try {
    mpapic::list_foam_series(dir);
  } catch (const std::runtime_error&) {
  }
  return 0;
}

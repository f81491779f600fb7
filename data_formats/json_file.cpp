#include "data_formats/json_file.hpp"

#include <fstream>
#include <stdexcept>

#include "data_formats/file_write.hpp"

namespace mpapic {

nlohmann::json read_json_file(const std::filesystem::path& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) throw std::runtime_error(file.string() + ": is a directory; expected a JSON file");
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw std::runtime_error(file.string() + ": not JSON: " + e.what());
  }
}

void write_json_file(const nlohmann::json& j, const std::filesystem::path& file) {
  write_text_file(file, j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

}  // namespace mpapic

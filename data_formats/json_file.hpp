#pragma once
// Reading and writing whole JSON files with errors that name the file.
#include <filesystem>

#include <nlohmann/json.hpp>

namespace mpapic {

// Throws std::runtime_error "FILE: cannot open" / "FILE: not JSON: <parser message>".
nlohmann::json read_json_file(const std::filesystem::path& file);
// Indented by 2, through a temporary and a rename; throws WriteError "FILE: ...".
void write_json_file(const nlohmann::json& j, const std::filesystem::path& file);

}  // namespace mpapic

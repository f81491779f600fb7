#include "compare/paraview_script.hpp"

#include <cstdio>

#include "data_formats/file_write.hpp"
#include "data_formats/foam_native.hpp"

namespace mpapic::compare {
namespace fs = std::filesystem;

namespace {

// compare/paraview_side_by_side.py as it is in the source tree (compare/CMakeLists.txt).
constexpr const char* script_template =
#include "paraview_side_by_side.inc"
    ;

void fill(std::string& text, const std::string& key, const std::string& value) {
  for (std::size_t at; (at = text.find(key)) != std::string::npos;) text.replace(at, key.size(), value);
}

// A Python string literal of a path: backslashes and quotes escaped.
std::string python_text(const std::string& s) {
  std::string out;
  for (char ch : s) out += ch == '\\' || ch == '"' ? std::string("\\") + ch : std::string(1, ch);
  return out;
}

}  // namespace

fs::path write_paraview_script(const fs::path& out, const fs::path& reference, const std::vector<fs::path>& tests, double time,
                               const std::string& foam_velocity) {
  if (!is_foam_case(reference)) return {};
  const fs::path* apic = nullptr;
  for (auto& t : tests)
    if (fs::exists(t / "fields.pvd")) {
      apic = &t;
      break;
    }
  if (!apic) return {};
  const bool decomposed = inspect_foam_case(reference, foam_velocity).decomposed;
  std::string text = script_template;
  char t[32];
  std::snprintf(t, sizeof t, "%.17g", time);
  fill(text, "@APIC@", python_text(fs::absolute(*apic).lexically_normal().string()));
  fill(text, "@OPENFOAM@", python_text(fs::absolute(reference).lexically_normal().string()));
  fill(text, "@DECOMPOSED@", decomposed ? "True" : "False");
  fill(text, "@TIME@", t);
  fill(text, "@VELOCITY@", python_text(foam_velocity));
  const fs::path file = out / "side_by_side.py";
  write_text_file(file, text);
  return file;
}

}  // namespace mpapic::compare

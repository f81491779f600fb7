#pragma once
// Runs OpenFOAM's icoFoam cavity tutorial for two time steps in a temporary directory,
// then foamToVTK (XML and -legacy): real OpenFOAM output for the reader tests.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace mpapic::testing {

inline bool have_openfoam() { return std::system("command -v icoFoam >/dev/null 2>&1 && command -v foamToVTK >/dev/null 2>&1") == 0; }

// Returns the case directory ("" when OpenFOAM or the tutorial is missing). The last
// time written is 0.01 (two steps of 0.005).
inline std::filesystem::path run_cavity(const std::string& tag) {
  namespace fs = std::filesystem;
  fs::path src = "/usr/share/doc/openfoam-examples/examples/incompressible/icoFoam/cavity/cavity";
  if (!have_openfoam() || !fs::exists(src)) return {};
  fs::path dir = fs::temp_directory_path() / ("mpapic_cavity_" + tag);
  fs::remove_all(dir);
  fs::copy(src, dir, fs::copy_options::recursive);
  std::string cmd = "cd '" + dir.string() + "' && export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam} && "
                    "sed -i -e 's/^endTime .*/endTime 0.01;/' -e 's/^writeInterval .*/writeInterval 1;/' system/controlDict && "
                    "blockMesh > log.blockMesh 2>&1 && icoFoam > log.icoFoam 2>&1 && "
                    "foamToVTK > log.foamToVTK 2>&1 && foamToVTK -legacy > log.legacy 2>&1";
  if (std::system(cmd.c_str()) != 0) return {};
  return dir;
}

// The internalField of an ASCII volVectorField file (the values OpenFOAM wrote).
inline std::vector<std::array<double, 3>> read_ascii_vector_field(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  auto at = s.find("internalField");
  auto open = s.find('(', s.find('\n', at));
  std::vector<std::array<double, 3>> out;
  std::regex re(R"(\(\s*([-+0-9.eE]+)\s+([-+0-9.eE]+)\s+([-+0-9.eE]+)\s*\))");
  auto close = s.find("\n)", open);
  for (std::sregex_iterator it(s.begin() + open + 1, s.begin() + close, re), end; it != end; ++it)
    out.push_back({std::stod((*it)[1]), std::stod((*it)[2]), std::stod((*it)[3])});
  return out;
}

}  // namespace mpapic::testing

#pragma once
// Runs OpenFOAM's icoFoam cavity tutorial for two time steps in a temporary directory:
// then foamToVTK (XML and -legacy) for the foamToVTK reader tests, or left as an OpenFOAM
// user keeps it (decomposed, binary) for the native reader tests.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <vtkDataArray.h>

namespace mpapic::testing {

// The cavity's folder: one per test process, so tests that run side by side (ctest -j, a
// second checkout's suite) never share one while OpenFOAM writes it.
inline std::filesystem::path cavity_dir(const std::string& tag) {
  return std::filesystem::temp_directory_path() / ("mpapic_cavity_" + tag + "_" + std::to_string(::getpid()));
}

inline bool have_openfoam() { return std::system("command -v icoFoam >/dev/null 2>&1 && command -v foamToVTK >/dev/null 2>&1") == 0; }

// Returns the case directory ("" when OpenFOAM or the tutorial is missing). The last
// time written is 0.01 (two steps of 0.005).
inline std::filesystem::path run_cavity(const std::string& tag) {
  namespace fs = std::filesystem;
  fs::path src = "/usr/share/doc/openfoam-examples/examples/incompressible/icoFoam/cavity/cavity";
  if (!have_openfoam() || !fs::exists(src)) return {};
  fs::path dir = cavity_dir(tag);
  fs::remove_all(dir);
  fs::copy(src, dir, fs::copy_options::recursive);
  std::string cmd = "cd '" + dir.string() + "' && export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam} && "
                    "sed -i -e 's/^endTime .*/endTime 0.01;/' -e 's/^writeInterval .*/writeInterval 1;/' system/controlDict && "
                    "blockMesh > log.blockMesh 2>&1 && icoFoam > log.icoFoam 2>&1 && "
                    "foamToVTK > log.foamToVTK 2>&1 && foamToVTK -legacy > log.legacy 2>&1";
  if (std::system(cmd.c_str()) != 0) return {};
  return dir;
}

// The cavity as an OpenFOAM user keeps it, for the native reader: `ranks` > 1 runs
// decomposePar and `mpirun -np ranks icoFoam -parallel` and leaves processor*/ as they are
// (no reconstructPar, no foamToVTK); `binary` sets writeFormat binary, `compressed`
// writeCompression on (U.gz). "" when OpenFOAM (or mpirun for ranks > 1) is missing or a
// step fails (log.* in the folder).
inline std::filesystem::path run_cavity_as_kept(const std::string& tag, int ranks, bool binary, bool compressed = false) {
  namespace fs = std::filesystem;
  fs::path src = "/usr/share/doc/openfoam-examples/examples/incompressible/icoFoam/cavity/cavity";
  if (!have_openfoam() || !fs::exists(src)) return {};
  if (ranks > 1 && std::system("command -v mpirun >/dev/null 2>&1") != 0) return {};
  fs::path dir = cavity_dir(tag);
  fs::remove_all(dir);
  fs::copy(src, dir, fs::copy_options::recursive);
  std::ofstream(dir / "system/decomposeParDict")
      << "FoamFile { version 2.0; format ascii; class dictionary; object decomposeParDict; }\n"
      << "numberOfSubdomains " << ranks << ";\nmethod simple;\nsimpleCoeffs { n (" << ranks << " 1 1); delta 0.001; }\n";
  std::string cmd = "cd '" + dir.string() + "' && export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam} && "
                    "sed -i -e 's/^endTime .*/endTime 0.01;/' -e 's/^writeInterval .*/writeInterval 1;/' " +
                    std::string(binary ? "-e 's/^writeFormat .*/writeFormat binary;/' " : "") +
                    std::string(compressed ? "-e 's/^writeCompression .*/writeCompression on;/' " : "") + "system/controlDict && "
                    "blockMesh > log.blockMesh 2>&1 && ";
  if (ranks > 1)
    cmd += "decomposePar > log.decomposePar 2>&1 && mpirun " + std::string(::geteuid() == 0 ? "--allow-run-as-root " : "") +
           "--oversubscribe -np " + std::to_string(ranks) + " icoFoam -parallel > log.icoFoam 2>&1";
  else
    cmd += "icoFoam > log.icoFoam 2>&1";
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

// How far a cell array is from the values OpenFOAM wrote (cell c, component q): the
// largest |difference| and the largest |value| it is measured against.
struct FieldDifference {
  double largest_difference = 0, largest_value = 0;
};
inline FieldDifference field_difference(vtkDataArray* a, const std::vector<std::array<double, 3>>& written) {
  FieldDifference d;
  for (std::size_t c = 0; c < written.size(); ++c)
    for (int q = 0; q < 3; ++q) {
      d.largest_difference = std::max(d.largest_difference, std::abs(a->GetComponent(vtkIdType(c), q) - written[c][q]));
      d.largest_value = std::max(d.largest_value, std::abs(written[c][q]));
    }
  return d;
}

}  // namespace mpapic::testing

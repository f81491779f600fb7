#pragma once
// compare's first stage: the run directories as series of frames sampled on the case grid
// (an APIC run's fields.pvd, an OpenFOAM case's cell data resampled), the case each
// run recorded, and each run's solver record (wall time, steps, pressure iterations).
// Every error while reading names the file.

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "compare/sampled_field.hpp"
#include "data_formats/case_file.hpp"

namespace mpapic::compare {

// Bad input (a missing or unreadable file, a grid that does not match): the message
// names the file. The command exits with status 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Runs `read` and turns whatever it throws (a parse error "stod", std::bad_alloc from a
// corrupt size, a JSON type error) into an InputError that starts with `file`.
template <class F>
auto reading(const std::filesystem::path& file, F&& read) -> decltype(read()) {
  try {
    return read();
  } catch (const InputError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw InputError(file.string() + ": cannot be read (a size in the file is larger than memory: corrupt?)");
  } catch (const std::exception& e) {
    std::string what = e.what();
    throw InputError(what.rfind(file.string(), 0) == 0 ? what : file.string() + ": " + what);
  }
}

// One run's frames, each loaded on demand and sampled onto the comparison grid.
class RunSeries {
 public:
  virtual ~RunSeries() = default;
  std::string label, solver;  // solver: "apic" | "openfoam"
  std::filesystem::path dir;
  nlohmann::json run_json;    // RUN/run.json (APIC) or null
  std::vector<double> times;
  virtual SampledFrame load(std::size_t i) = 0;
  // The frame at time t: an output time (within eps), or linear interpolation between the
  // two around it. Frames are visited in time order: two are cached.
  SampledFrame at(double t, double eps);

 private:
  std::map<std::size_t, SampledFrame> cache_;
  const SampledFrame& cached(std::size_t i);
};

// fields.pvd: an APIC run; system/controlDict: an OpenFOAM case, read as it is
// (reconstructed or decomposed, data_formats/foam_native.hpp); else VTK/ or
// *.vt[mk].series: foamToVTK output. `foam_velocity` names OpenFOAM's velocity field.
// Throws InputError naming the folder.
std::unique_ptr<RunSeries> open_run(const std::filesystem::path& dir, const SampleGrid& g, const std::string& foam_velocity);

// RUN/run.json, or null when the run has none.
nlohmann::json read_run_json(const std::filesystem::path& dir);

// The case a run recorded in its run.json: "case_toml" (the resolved case, overrides
// applied), else a path in "case_file" / "case" with "overrides".
struct RecordedCase {
  Case c;
  std::string source;
};
std::optional<RecordedCase> recorded_case(const nlohmann::json& run_json, const std::filesystem::path& dir);
std::vector<std::string> recorded_overrides(const nlohmann::json& run_json);

// What each solver recorded about its own run (metrics.md RUN "record"): wall seconds,
// steps, pressure iterations per step (mean, max); OpenFOAM's from foam_run.json and
// log.<solver> (time steps, p-solver iterations summed per step). Missing: null.
nlohmann::json solver_record(const RunSeries& run);

}  // namespace mpapic::compare

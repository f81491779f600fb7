#pragma once
// mpapic compare: read the reference and the test runs, resample them onto the case grid,
// pair frames by time and write metrics.json, series.csv, spectra.csv, pdf.csv and
// images/*.png (data_formats/metrics.md).

#include <filesystem>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace mpapic::compare {

// Bad input (a missing or unreadable file, a grid that does not match): the message
// names the file. The command exits with status 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CompareOptions {
  std::filesystem::path reference;
  std::vector<std::filesystem::path> tests;
  std::filesystem::path out;
  std::optional<std::filesystem::path> case_file;  // else the case recorded in a run.json
  std::vector<std::string> overrides;              // --set key=value on the case file
  std::string command_line;                        // for provenance
  std::ostream* progress = nullptr;                // one line per frame
  int pdf_bins = 81;
  int vortex_min_area = 4;
};

void run_compare(const CompareOptions& options);

}  // namespace mpapic::compare

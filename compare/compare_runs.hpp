#pragma once
// mpapic compare: read the reference and the test runs, resample them onto the case grid,
// pair frames by time and write metrics.json, series.csv, spectra.csv, pdf.csv and
// images/ (data_formats/metrics.md). run_compare names its stages; each stage below is a
// function of its own, tested in tests/unit/compare/.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "compare/run_inputs.hpp"  // InputError

namespace mpapic::compare {

struct CompareOptions {
  std::filesystem::path reference;
  std::vector<std::filesystem::path> tests;
  std::filesystem::path out;
  std::optional<std::filesystem::path> case_file;  // else the case recorded in a run.json
  std::vector<std::string> overrides;              // --set key=value on the case file
  std::string foam_velocity = "U";                 // OpenFOAM's velocity field (--foam-velocity)
  std::ostream* progress = nullptr;                // one line per frame
  int pdf_bins = 81;
  int vortex_min_area = 4;
};

void run_compare(const CompareOptions& options);

// Stage 2. The comparison times: the reference's output times inside every test run's
// span (within eps); `averaged` marks t >= average_from (every time when none is);
// images at the first averaged time and the last time.
struct Timeline {
  std::vector<double> times;
  std::vector<bool> averaged;
  double average_start = 0, eps = 0;
  std::vector<std::size_t> image_frames;
};
Timeline comparison_times(const std::vector<std::vector<double>>& run_times, double output_interval, double average_from);

// Stage 4. Time averages of one series over the averaged frames, as metrics.md AVERAGE:
// {"mean", "standard_error", "effective_samples"}; null without a finite value.
nlohmann::json average_json(const std::vector<double>& series, const std::vector<bool>& averaged);
// Test / reference ratio of time means over the averaged frames, as metrics.md RATIO:
// {"ratio", "standard_error"}; null when it cannot be formed.
nlohmann::json ratio_json(const std::vector<double>& test, const std::vector<double>& reference,
                          const std::vector<bool>& averaged);

// Stage 5. The colour range of a field image: the `percentile` (0..1) of |value| over the
// points where `use` is 1 (finite values only); 1 when there are none or all are 0. A
// robust percentile, so a few extreme cells at a wall do not wash out the bulk.
double robust_range(const std::vector<const std::vector<double>*>& fields, const std::vector<std::uint8_t>& use,
                    double percentile);

}  // namespace mpapic::compare

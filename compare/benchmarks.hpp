#pragma once
// Benchmark quantities of a run from its forces.csv (c_D mean and max, c_L max, min and
// amplitude, lift frequency, Strouhal number) and the peak frequencies of its probe
// signals (probes.csv), over t >= from. JSON shapes: BENCH and "probes" in
// data_formats/metrics.md. Temporal spectra are appended to `rows`.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "compare/spectra.hpp"

#include "data_formats/case_file.hpp"
#include "data_formats/metrics.hpp"

namespace mpapic::compare {

// Whether a temporal PSD has a frequency worth calling "the" frequency (St): the window
// must hold at least min_periods periods of the highest bin, and that bin must stand
// min_contrast times above the median bin. Measured: channel_2d_ci's shedding peak stands
// 5e4 (APIC) to 1e9 (OpenFOAM) above it; vortex_sheet_2d_ci's disc c_L, broadband, 4..5.
inline constexpr double min_periods = 3, min_contrast = 20;
struct PeakTest {
  double frequency = 0;  // the highest bin, refined (peak_frequency)
  std::optional<double> contrast;
  double periods = 0;
  bool clear = false;
  std::string why_not;   // empty when clear
};
PeakTest dominant_peak(const Spectrum& psd, double duration);

// null without forces.csv or without an obstacle's _cd/_cl columns. Throws InputError
// (compare_runs.hpp) on an unreadable file.
nlohmann::json benchmark_of(const std::filesystem::path& run_dir, const Case& c, double from, const std::string& label,
                            std::vector<SpectrumRow>& rows);
// {} without probes.csv; one entry per non-constant column.
nlohmann::json probes_of(const std::filesystem::path& run_dir, const Case& c, double from, const std::string& label,
                         std::vector<SpectrumRow>& rows);

}  // namespace mpapic::compare

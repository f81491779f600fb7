#pragma once
// Benchmark quantities of a run from its forces.csv (c_D mean and max, c_L max, min and
// amplitude, lift frequency, Strouhal number) and the peak frequencies of its probe
// signals (probes.csv), over t >= from. JSON shapes: BENCH and "probes" in
// data_formats/metrics.md. Temporal spectra are appended to `rows`.

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "data_formats/case_file.hpp"
#include "data_formats/metrics.hpp"

namespace mpapic::compare {

// null without forces.csv or without an obstacle's _cd/_cl columns. Throws InputError
// (compare_runs.hpp) on an unreadable file.
nlohmann::json benchmark_of(const std::filesystem::path& run_dir, const Case& c, double from, const std::string& label,
                            std::vector<SpectrumRow>& rows);
// {} without probes.csv; one entry per non-constant column.
nlohmann::json probes_of(const std::filesystem::path& run_dir, const Case& c, double from, const std::string& label,
                         std::vector<SpectrumRow>& rows);

}  // namespace mpapic::compare

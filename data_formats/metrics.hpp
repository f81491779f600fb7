#pragma once
// mpapic compare's outputs (schema in data_formats/metrics.md): metrics.json and the
// long/wide CSV files series.csv, spectra.csv, pdf.csv; and reading metrics.json back
// (the flat "<run>.<metric>" map that mpapic check gates on).

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "data_formats/json_file.hpp"  // read_json_file, write_json_file

namespace mpapic {

inline constexpr const char* metrics_schema = "mpapic.metrics";
inline constexpr int metrics_schema_version = 1;

// A number with 17 significant digits; "" for nullopt or a non-finite value.
std::string csv_number(std::optional<double> v);
// JSON number, or null for nullopt / non-finite.
nlohmann::json json_number(std::optional<double> v);

struct SeriesRow {
  std::string run;
  double time = 0;
  std::vector<std::optional<double>> values;  // one per column after run,time
};
void write_series_csv(const std::filesystem::path& file, const std::vector<std::string>& columns,
                      const std::vector<SeriesRow>& rows);

struct SpectrumRow {
  std::string run, kind, signal;
  std::optional<double> time;  // nullopt: the time-averaged row ("mean")
  double k = 0, energy = 0;
};
void write_spectra_csv(const std::filesystem::path& file, const std::vector<SpectrumRow>& rows);

struct PdfRow {
  std::string run;
  std::optional<double> time;  // nullopt: pooled over the averaging window ("mean")
  double bin_center = 0, density = 0;
};
void write_pdf_csv(const std::filesystem::path& file, const std::vector<PdfRow>& rows);

// Reads metrics.json and checks schema and version; throws std::runtime_error naming the file.
nlohmann::json read_metrics_json(const std::filesystem::path& file);
// The "metrics" map of a metrics.json document.
std::map<std::string, double> flat_metrics(const nlohmann::json& doc);
// "<label>.<metric>" split at the last dot (labels may contain dots, metric names do not).
std::pair<std::string, std::string> split_metric_key(const std::string& key);

// The energy budget of an APIC run from its run.json "frames" (metrics.md, BUDGET):
// energies and running totals divided by `fluid_volume`, totals relative to the first
// output. Tolerant: missing keys become null; null without per-output energies.
nlohmann::json energy_budget_from_run_json(const nlohmann::json& run_json, double fluid_volume);

}  // namespace mpapic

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
inline constexpr int metrics_schema_version = 2;

// The shortest text that reads back as the same double (0.1 -> "0.1"); "" for nullopt or
// a non-finite value.
std::string csv_number(std::optional<double> v);
// JSON number, or null for nullopt / non-finite.
nlohmann::json json_number(std::optional<double> v);

struct SeriesRow {
  std::string run, region;  // region: whole | bulk | band (metrics.md REGIONS)
  double time = 0;
  std::vector<std::optional<double>> values;  // one per column after run,time
};
// Columns run,region,time then `columns`.
void write_series_csv(const std::filesystem::path& file, const std::vector<std::string>& columns,
                      const std::vector<SeriesRow>& rows);

struct SpectrumRow {
  std::string run, region, kind, signal;  // kind "shell_mean" etc.: the time mean (metrics.md)
  std::optional<double> time;             // nullopt (empty field): a row over the averaging window
  double k = 0, energy = 0;
};
void write_spectra_csv(const std::filesystem::path& file, const std::vector<SpectrumRow>& rows);

struct PdfRow {
  std::string run, region, kind;  // kind: "pooled" (over the averaging window) | "frame"
  std::string signal;             // vorticity | vorticity_x | vorticity_y | vorticity_z | vorticity_magnitude
  std::optional<double> time;     // the frame's time; nullopt (empty) for "pooled"
  double bin_center = 0, density = 0;
};
void write_pdf_csv(const std::filesystem::path& file, const std::vector<PdfRow>& rows);

// Reads metrics.json and checks schema and version; throws std::runtime_error naming the file.
nlohmann::json read_metrics_json(const std::filesystem::path& file);
// The "metrics" map of a metrics.json document.
std::map<std::string, double> flat_metrics(const nlohmann::json& doc);
// "<label>.<metric>" split at the last dot (labels may contain dots, metric names do not).
std::pair<std::string, std::string> split_metric_key(const std::string& key);


}  // namespace mpapic

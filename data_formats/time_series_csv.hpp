#pragma once
// probes.csv and forces.csv: a header line "time,<name>,<name>,..." and one row of numbers
// per sample (both solvers write the same columns).

#include <filesystem>
#include <string>
#include <vector>

namespace mpapic {

struct TimeSeriesTable {
  std::vector<std::string> columns;          // without "time"
  std::vector<double> time;
  std::vector<std::vector<double>> values;   // values[column][sample]
  std::string warning;  // non-empty: an unterminated last row was dropped (file:line and why)
  const std::vector<double>* find(const std::string& column) const;
};

// Throws std::runtime_error "file:line: ..." on a bad header, a short row or a non-number.
// The rows are appended while a run goes: a last row without its line end is a row cut
// by a killed writer, dropped with `warning` set; any complete row must be well formed.
TimeSeriesTable read_time_series_csv(const std::filesystem::path& file);

}  // namespace mpapic

#pragma once
// mpapic check: a metrics.json (its flat "metrics" map) against a stored reference.
// Each reference entry is one row: value, reference, tolerance, pass. Missing or
// non-numeric metrics are bad input, not failures: the run did not produce what the
// reference names, so the comparison cannot be made.

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "data_formats/reference.hpp"

namespace mpapic {

struct MetricsFile {
  std::filesystem::path path;
  std::map<std::string, nlohmann::json> metrics;  // the flat "metrics" map, as stored
  nlohmann::json provenance = nlohmann::json::object();
  std::string case_name;
};

// Throws ReferenceError naming the file (and key) when unreadable or without "metrics".
MetricsFile read_metrics_file(const std::filesystem::path& file);

enum class CheckStatus { pass, fail, missing, not_a_number, no_reference_value };

struct CheckRow {
  std::string metric;
  std::optional<double> value;
  std::optional<double> reference;
  Tolerance tolerance;
  CheckStatus status = CheckStatus::fail;
  bool passed() const { return status == CheckStatus::pass; }
  bool bad_input() const { return status == CheckStatus::missing || status == CheckStatus::not_a_number; }
};

std::vector<CheckRow> check_metrics(const MetricsFile& m, const ReferenceMetrics& ref);

// The table printed by mpapic check (metric, value, reference, tolerance, pass).
std::string format_check_table(const std::vector<CheckRow>& rows);

// A new reference: values from `m`, tolerances and notes kept from `old`; metrics named in
// `old` must be present and numeric (ReferenceError otherwise). `provenance` is stored as is.
ReferenceMetrics updated_reference(const ReferenceMetrics& old, const MetricsFile& m,
                                   nlohmann::json provenance);

// Provenance of an --update: mpapic version, git revision, UTC time, host, metrics file.
nlohmann::json update_provenance(const MetricsFile& m);

}  // namespace mpapic

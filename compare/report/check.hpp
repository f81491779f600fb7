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

// What --update may write. A row that passes its gate (or has no value yet) takes its new
// value; a failing row moves only with a reason (`accept_reason`, recorded in the row with
// the time and the metrics' git revision), so a reference never drifts past its own
// tolerance unnoticed; an interval's bounds are never moved (a published range or a
// physical bound: edit it by hand, with a note). Tolerances and notes are kept.
struct ReferenceUpdate {
  ReferenceMetrics reference;
  std::vector<std::string> refused;  // "metric: why" for each row that may not move; write nothing then
  std::vector<std::string> accepted;  // the failing rows moved with accept_reason
};

// Metrics named in `old` must be present and numeric (ReferenceError otherwise).
// `provenance` is stored as is.
ReferenceUpdate updated_reference(const ReferenceMetrics& old, const MetricsFile& m, nlohmann::json provenance,
                                  const std::string& accept_reason = "");

// Provenance of an --update: mpapic version, git revision, UTC time, host, metrics file.
nlohmann::json update_provenance(const MetricsFile& m);

}  // namespace mpapic

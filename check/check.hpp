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

// The Student t quantile: the x with P(T <= x) = p, T with `dof` degrees of freedom
// (0 < p < 1, dof >= 1).
double student_t_quantile(double p, int dof);

// Tolerances from an ensemble (check --ensemble): the per-metric form of the ensemble
// consistency test of climate models (Baker et al. 2015, CESM-ECT). N runs that differ only
// in something physically irrelevant (the particles' seed) give each metric's mean m and
// sample spread s; a new run of the same physics belongs to that ensemble when
// |x - m| <= k s sqrt(1 + 1/N), Student t's prediction interval for one more member, with
// k = t(1 - alpha / (2 M), N - 1) over the M rows gated this way, so a member fails the
// whole reference by chance with probability <= alpha. So a gate is as wide as chaos and
// no wider: a change of the code larger than that fails. Rows whose value the seed does
// not move (OpenFOAM's, s = 0) keep their tolerance; intervals keep their band.
// The means go through updated_reference first: a mean outside its old gate is a change,
// refused unless accept_reason is given. Members must come from one build (the same
// git_revision in their provenance) and hold every metric the reference names.
struct EnsembleUpdate : ReferenceUpdate {
  std::vector<std::string> gated;          // rows given an ensemble tolerance
  std::vector<std::string> deterministic;  // rows the seed does not move: tolerance kept
  std::vector<std::string> band_too_narrow;  // intervals narrower than the ensemble's spread
  std::vector<std::string> bands;            // every interval beside the ensemble's interval (to set a band by hand)
  double k = 0.0;
};
EnsembleUpdate ensemble_reference(const ReferenceMetrics& old, const std::vector<MetricsFile>& members,
                                  double false_failure, nlohmann::json provenance,
                                  const std::string& accept_reason = "");

// Provenance of an --update: mpapic version, git revision, UTC time, host, metrics file.
nlohmann::json update_provenance(const MetricsFile& m);

}  // namespace mpapic

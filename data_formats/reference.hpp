#pragma once
// Stored reference metrics (tests/reference/NAME.json): per metric a reference value and
// a tolerance. The format is documented in data_formats/reference_metrics.md.
// read_reference throws ReferenceError("FILE: metrics.KEY: expected ..., got ...").

#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace mpapic {

class ReferenceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class ToleranceKind { absolute, relative, interval };
const char* to_string(ToleranceKind k);

struct Tolerance {
  ToleranceKind kind = ToleranceKind::relative;
  double amount = 0.0;  // absolute: |v - ref| <= amount; relative: |v - ref| <= amount |ref|
  double min = 0.0;     // interval: min <= v <= max (fixed bounds, e.g. a published range)
  double max = 0.0;
  // Does `value` pass against `reference` (ignored for interval)? NaN never passes.
  bool admits(double value, std::optional<double> reference) const;
  std::string describe() const;  // "abs 0.05", "rel 10%", "[0.29, 0.31]"
};

// A value moved past its own tolerance by hand (check --update --accept "reason"): the
// gate failed, and someone said why the new value is right. Kept in the row for good.
struct Acceptance {
  std::string reason;
  std::string time;                      // UTC, ISO 8601
  std::string git_revision;              // of the build whose metrics were accepted
  std::optional<double> previous_value;  // the value the gate held before
  double value = 0.0;                    // the value accepted
};

// Where an ensemble tolerance came from (check --ensemble): N runs differing only in the
// particles' seed, their mean and spread, and the factor k of the prediction interval.
struct EnsembleRecord {
  int members = 0;
  double mean = 0.0;
  double stdev = 0.0;          // sample standard deviation over the members
  double k = 0.0;              // amount = k stdev sqrt(1 + 1/members)
  double false_failure = 0.0;  // chance that a member of the same ensemble fails some row
  int gated_rows = 0;          // the rows sharing that chance (Bonferroni)
  std::string replaced;        // the hand-set tolerance and note the first ensemble replaced
};

struct ReferenceEntry {
  std::optional<double> value;  // empty: a template entry not yet filled by --update
  Tolerance tolerance;
  std::string note;             // why this tolerance (the physics), kept by --update
  std::vector<Acceptance> accepted = {};  // oldest first
  std::optional<EnsembleRecord> ensemble = {};
};

struct ReferenceMetrics {
  std::string description;
  nlohmann::json provenance = nlohmann::json::object();
  std::map<std::string, ReferenceEntry> metrics;
};

// Parses "absolute:0.05", "relative:0.1", "interval:0.29:0.31" (the --default-tolerance form).
Tolerance parse_tolerance(const std::string& text);

ReferenceMetrics read_reference(const std::filesystem::path& file);
ReferenceMetrics parse_reference(const nlohmann::json& doc, const std::string& source_name);
nlohmann::json to_json(const ReferenceMetrics& ref);
void write_reference(const std::filesystem::path& file, const ReferenceMetrics& ref);

}  // namespace mpapic

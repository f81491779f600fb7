#include "compare/report/check.hpp"

#include <array>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "data_formats/metrics.hpp"
#include "data_formats/provenance.hpp"
#include "mpapic_version.hpp"

namespace mpapic {

MetricsFile read_metrics_file(const std::filesystem::path& file) {
  nlohmann::json doc;
  try {
    doc = read_metrics_json(file);  // schema and version checked there
  } catch (const std::runtime_error& e) {
    throw ReferenceError(e.what());
  }
  MetricsFile m;
  m.path = file;
  // The raw values, not flat_metrics(): a non-number under a named key is bad input, not absent.
  for (const auto& [k, v] : doc.at("metrics").items()) m.metrics.emplace(k, v);
  if (doc.contains("provenance")) m.provenance = doc.at("provenance");
  if (doc.contains("case") && doc.at("case").is_object() && doc.at("case").contains("name") &&
      doc.at("case").at("name").is_string())
    m.case_name = doc.at("case").at("name").get<std::string>();
  return m;
}

std::vector<CheckRow> check_metrics(const MetricsFile& m, const ReferenceMetrics& ref) {
  std::vector<CheckRow> rows;
  for (const auto& [key, entry] : ref.metrics) {
    CheckRow r;
    r.metric = key;
    r.reference = entry.value;
    r.tolerance = entry.tolerance;
    auto it = m.metrics.find(key);
    if (it == m.metrics.end()) {
      r.status = CheckStatus::missing;
    } else if (!it->second.is_number()) {
      // null is how JSON carries NaN/inf: a metric that could not be computed.
      r.status = CheckStatus::not_a_number;
    } else {
      r.value = it->second.get<double>();
      if (!entry.value && entry.tolerance.kind != ToleranceKind::interval)
        r.status = CheckStatus::no_reference_value;
      else
        r.status = entry.tolerance.admits(*r.value, entry.value) ? CheckStatus::pass : CheckStatus::fail;
    }
    rows.push_back(r);
  }
  return rows;
}

namespace {
std::string number(std::optional<double> v) {
  if (!v) return "-";
  std::ostringstream s;
  s << std::setprecision(6) << *v;
  return s.str();
}
const char* status_word(CheckStatus s) {
  switch (s) {
    case CheckStatus::pass: return "pass";
    case CheckStatus::fail: return "FAIL";
    case CheckStatus::missing: return "MISSING";
    case CheckStatus::not_a_number: return "NOT A NUMBER";
    case CheckStatus::no_reference_value: return "FAIL (no reference value)";
  }
  return "?";
}
}  // namespace

std::string format_check_table(const std::vector<CheckRow>& rows) {
  std::vector<std::array<std::string, 5>> cells{{"metric", "value", "reference", "tolerance", "pass"}};
  for (const auto& r : rows)
    cells.push_back({r.metric, number(r.value), number(r.reference), r.tolerance.describe(),
                     status_word(r.status)});
  std::array<std::size_t, 5> width{};
  for (const auto& row : cells)
    for (std::size_t c = 0; c < 5; ++c) width[c] = std::max(width[c], row[c].size());
  std::ostringstream out;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    for (std::size_t c = 0; c < 5; ++c) {
      out << std::left << std::setw(static_cast<int>(width[c])) << cells[i][c];
      out << (c + 1 < 5 ? "  " : "\n");
    }
    if (i == 0) {
      for (std::size_t c = 0; c < 5; ++c) out << std::string(width[c], '-') << (c + 1 < 5 ? "  " : "\n");
    }
  }
  return out.str();
}

ReferenceUpdate updated_reference(const ReferenceMetrics& old, const MetricsFile& m, nlohmann::json provenance,
                                  const std::string& accept_reason) {
  ReferenceUpdate up;
  up.reference = old;
  up.reference.provenance = std::move(provenance);
  const std::string revision = m.provenance.contains("git_revision") && m.provenance.at("git_revision").is_string()
                                   ? m.provenance.at("git_revision").get<std::string>()
                                   : std::string(git_revision);
  const std::string now = utc_timestamp();
  for (const auto& row : check_metrics(m, old)) {
    if (row.status == CheckStatus::missing)
      throw ReferenceError(m.path.string() + ": metrics." + row.metric + ": missing (named in the reference)");
    if (row.status == CheckStatus::not_a_number)
      throw ReferenceError(m.path.string() + ": metrics." + row.metric + ": expected a number, got " +
                           std::string(m.metrics.at(row.metric).type_name()));
    ReferenceEntry& entry = up.reference.metrics.at(row.metric);
    if (row.status == CheckStatus::fail) {
      if (entry.tolerance.kind == ToleranceKind::interval) {
        up.refused.push_back(row.metric + ": " + number(row.value) + " lies outside its fixed band " +
                             entry.tolerance.describe() + " (--update never moves a band: edit min/max by hand, with a note)");
        continue;
      }
      if (accept_reason.empty()) {
        up.refused.push_back(row.metric + ": " + number(row.value) + " is outside " +
                             entry.tolerance.describe() + " of " + number(row.reference) +
                             " (--accept \"why the new value is right\" moves it)");
        continue;
      }
      entry.accepted.push_back(Acceptance{accept_reason, now, revision, entry.value, *row.value});
      up.accepted.push_back(row.metric);
    }
    entry.value = *row.value;
  }
  return up;
}

nlohmann::json update_provenance(const MetricsFile& m) {
  nlohmann::json p;
  p["written_by"] = "mpapic check --update";
  p["mpapic_version"] = version;
  p["git_revision"] = git_revision;
  p["time"] = utc_timestamp();
  p["host"] = host_name();
  std::error_code ec;
  auto abs = std::filesystem::absolute(m.path, ec);
  p["metrics_file"] = ec ? m.path.string() : abs.lexically_normal().string();
  if (!m.case_name.empty()) p["case"] = m.case_name;
  p["metrics_provenance"] = m.provenance;
  return p;
}

}  // namespace mpapic

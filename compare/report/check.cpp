#include "compare/report/check.hpp"

#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "mpapic_version.hpp"

namespace mpapic {

MetricsFile read_metrics_file(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw ReferenceError(file.string() + ": cannot open the metrics file");
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw ReferenceError(file.string() + ": not valid JSON: " + e.what());
  }
  if (!doc.is_object() || !doc.contains("metrics") || !doc.at("metrics").is_object())
    throw ReferenceError(file.string() + ": metrics: expected a \"metrics\" object mapping names to numbers");
  MetricsFile m;
  m.path = file;
  for (const auto& [k, v] : doc.at("metrics").items()) m.metrics.emplace(k, v);
  if (doc.contains("provenance")) m.provenance = doc.at("provenance");
  if (doc.contains("case") && doc.at("case").is_string()) m.case_name = doc.at("case").get<std::string>();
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

ReferenceMetrics updated_reference(const ReferenceMetrics& old, const MetricsFile& m,
                                   nlohmann::json provenance) {
  ReferenceMetrics ref = old;
  ref.provenance = std::move(provenance);
  for (auto& [key, entry] : ref.metrics) {
    auto it = m.metrics.find(key);
    if (it == m.metrics.end())
      throw ReferenceError(m.path.string() + ": metrics." + key + ": missing (named in the reference)");
    if (!it->second.is_number())
      throw ReferenceError(m.path.string() + ": metrics." + key + ": expected a number, got " +
                           std::string(it->second.type_name()));
    entry.value = it->second.get<double>();
  }
  return ref;
}

nlohmann::json update_provenance(const MetricsFile& m) {
  char host[256] = "unknown";
  gethostname(host, sizeof host - 1);
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", &utc);
  nlohmann::json p;
  p["written_by"] = "mpapic check --update";
  p["mpapic_version"] = version;
  p["git_revision"] = git_revision;
  p["time"] = stamp;
  p["host"] = host;
  std::error_code ec;
  auto abs = std::filesystem::absolute(m.path, ec);
  p["metrics_file"] = ec ? m.path.string() : abs.lexically_normal().string();
  if (!m.case_name.empty()) p["case"] = m.case_name;
  p["metrics_provenance"] = m.provenance;
  return p;
}

}  // namespace mpapic

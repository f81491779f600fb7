#include "check/check.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <map>
#include <stdexcept>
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

namespace {

// The regularized incomplete beta function I_x(a, b), by its continued fraction (modified
// Lentz), on the side of x where it converges fast.
double incomplete_beta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  if (x > (a + 1) / (a + b + 2)) return 1 - incomplete_beta(b, a, 1 - x);
  const double tiny = 1e-300;
  const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x)) / a;
  double f = 1, c = 1, d = 0;
  for (int i = 0; i <= 400; ++i) {
    const int m = i / 2;
    double numerator;
    if (i == 0) numerator = 1;
    else if (i % 2 == 0) numerator = m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m));
    else numerator = -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1));
    d = 1 + numerator * d;
    d = std::abs(d) < tiny ? tiny : d;
    d = 1 / d;
    c = 1 + numerator / c;
    c = std::abs(c) < tiny ? tiny : c;
    const double step = c * d;
    f *= step;
    if (std::abs(1 - step) < 1e-15) break;
  }
  return front * (f - 1);
}

double student_t_cdf(double t, int dof) {
  const double tail = 0.5 * incomplete_beta(0.5 * dof, 0.5, dof / (dof + t * t));
  return t >= 0 ? 1 - tail : tail;
}

}  // namespace

double student_t_quantile(double p, int dof) {
  if (!(p > 0 && p < 1) || dof < 1) throw std::invalid_argument("student_t_quantile: expected 0 < p < 1 and dof >= 1");
  if (p < 0.5) return -student_t_quantile(1 - p, dof);
  double lo = 0, hi = 1;
  while (student_t_cdf(hi, dof) < p) hi *= 2;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (student_t_cdf(mid, dof) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

EnsembleUpdate ensemble_reference(const ReferenceMetrics& old, const std::vector<MetricsFile>& members,
                                  double false_failure, nlohmann::json provenance, const std::string& accept_reason) {
  const int n = static_cast<int>(members.size());
  if (n < 3) throw ReferenceError("--ensemble: expected at least 3 metrics files (runs differing in apic.seed), got " +
                                  std::to_string(n));
  if (!(false_failure > 0 && false_failure < 1))
    throw ReferenceError("--false-failure: expected a probability in (0, 1), got " + number(false_failure));
  auto revision_of = [](const MetricsFile& m) {
    const auto& p = m.provenance;
    return p.contains("git_revision") && p.at("git_revision").is_string() ? p.at("git_revision").get<std::string>() : "";
  };
  for (const auto& m : members)
    if (revision_of(m) != revision_of(members.front()))
      throw ReferenceError(m.path.string() + ": provenance.git_revision: expected " + revision_of(members.front()) + " as in " +
                           members.front().path.string() + " (an ensemble of two builds mixes a change into the spread)");

  // Each row's mean and spread over the members; the means stand in for one metrics file.
  MetricsFile means = members.front();
  means.path = members.front().path.parent_path() / ("mean of " + std::to_string(n) + " ensemble members");
  std::map<std::string, std::pair<double, double>> spread;  // metric -> (mean, sample standard deviation)
  for (const auto& [key, entry] : old.metrics) {
    std::vector<double> x;
    for (const auto& m : members) {
      auto it = m.metrics.find(key);
      if (it == m.metrics.end()) throw ReferenceError(m.path.string() + ": metrics." + key + ": missing (named in the reference)");
      if (!it->second.is_number())
        throw ReferenceError(m.path.string() + ": metrics." + key + ": expected a number, got " + std::string(it->second.type_name()));
      x.push_back(it->second.get<double>());
    }
    double mean = 0, ss = 0;
    for (double v : x) mean += v / n;
    for (double v : x) ss += (v - mean) * (v - mean);
    spread[key] = {mean, std::sqrt(ss / (n - 1))};
    means.metrics[key] = mean;
  }

  EnsembleUpdate up;
  static_cast<ReferenceUpdate&>(up) = updated_reference(old, means, std::move(provenance), accept_reason);
  if (!up.refused.empty()) return up;
  for (const auto& [key, ms] : spread) {
    const auto& entry = old.metrics.at(key);
    const bool moved = ms.second > 1e-12 * std::max(std::abs(ms.first), 1e-300);  // round-off is not chaos
    if (entry.tolerance.kind != ToleranceKind::interval && moved) up.gated.push_back(key);
    else if (entry.tolerance.kind != ToleranceKind::interval) up.deterministic.push_back(key);
  }
  const int rows = std::max<int>(1, static_cast<int>(up.gated.size()));
  up.k = student_t_quantile(1 - false_failure / (2 * rows), n - 1);
  const double widen = std::sqrt(1 + 1.0 / n);
  for (const auto& key : up.gated) {
    const auto [mean, stdev] = spread.at(key);
    ReferenceEntry& entry = up.reference.metrics.at(key);
    EnsembleRecord r{n, mean, stdev, up.k, false_failure, rows, ""};
    // The hand-set tolerance this replaces, kept once: a later ensemble replaces an ensemble's.
    r.replaced = entry.ensemble ? entry.ensemble->replaced
                                : entry.tolerance.describe() + (entry.note.empty() ? "" : ": " + entry.note);
    entry.tolerance = Tolerance{ToleranceKind::absolute, up.k * stdev * widen, 0, 0};
    entry.note = "ensemble of " + std::to_string(n) + " seeds: mean " + number(mean) + ", spread " + number(stdev) +
                 "; +-" + number(up.k) + " spreads (x sqrt(1 + 1/" + std::to_string(n) + ")) lets a run of the same physics fail some of " +
                 std::to_string(rows) + " such rows with chance " + number(false_failure) + " (replaced: " + r.replaced + ")";
    entry.ensemble = r;
  }
  // An interval narrower than the ensemble's prediction interval fails by chance alone.
  for (const auto& [key, ms] : spread) {
    const auto& t = old.metrics.at(key).tolerance;
    if (t.kind != ToleranceKind::interval) continue;
    const double half = up.k * ms.second * widen;
    const std::string line = key + ": ensemble " + number(ms.first) + " +- " + number(half) + " against " + t.describe();
    up.bands.push_back(line);
    if (ms.second > 0 && (ms.first - half < t.min || ms.first + half > t.max)) up.band_too_narrow.push_back(line);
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

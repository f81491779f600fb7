// Reference-metrics files: parsing with errors that name the file and the key.
#include "data_formats/reference.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "data_formats/file_write.hpp"

namespace mpapic {

const char* to_string(ToleranceKind k) {
  switch (k) {
    case ToleranceKind::absolute: return "absolute";
    case ToleranceKind::relative: return "relative";
    case ToleranceKind::interval: return "interval";
  }
  return "?";
}

bool Tolerance::admits(double v, std::optional<double> ref) const {
  if (!std::isfinite(v)) return false;
  switch (kind) {
    case ToleranceKind::interval: return v >= min && v <= max;
    case ToleranceKind::absolute: return ref && std::abs(v - *ref) <= amount;
    case ToleranceKind::relative: return ref && std::abs(v - *ref) <= amount * std::abs(*ref);
  }
  return false;
}

std::string Tolerance::describe() const {
  std::ostringstream s;
  s.precision(4);
  switch (kind) {
    case ToleranceKind::absolute: s << "abs " << amount; break;
    case ToleranceKind::relative: s << "rel " << amount * 100 << "%"; break;
    case ToleranceKind::interval: s << "[" << min << ", " << max << "]"; break;
  }
  return s.str();
}

namespace {

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw ReferenceError(where + ": " + what);
}

std::string json_kind(const nlohmann::json& j) { return j.type_name(); }

double number_at(const nlohmann::json& e, const char* field, const std::string& where) {
  if (!e.contains(field)) fail(where, std::string("missing \"") + field + "\" (a number)");
  const auto& v = e.at(field);
  if (!v.is_number()) fail(where + "." + field, "expected a number, got " + json_kind(v));
  return v.get<double>();
}

Tolerance tolerance_from(const nlohmann::json& e, const std::string& where) {
  if (!e.contains("tolerance") || !e.at("tolerance").is_string())
    fail(where + ".tolerance", "expected \"absolute\", \"relative\" or \"interval\"");
  const std::string kind = e.at("tolerance").get<std::string>();
  Tolerance t;
  if (kind == "absolute" || kind == "relative") {
    t.kind = kind == "absolute" ? ToleranceKind::absolute : ToleranceKind::relative;
    t.amount = number_at(e, "amount", where);
    if (!(t.amount >= 0) || !std::isfinite(t.amount)) fail(where + ".amount", "expected a finite number >= 0");
  } else if (kind == "interval") {
    t.kind = ToleranceKind::interval;
    t.min = number_at(e, "min", where);
    t.max = number_at(e, "max", where);
    if (!std::isfinite(t.min) || !std::isfinite(t.max)) fail(where, "expected finite interval bounds min, max");
    if (!(t.min <= t.max)) fail(where, "interval min > max");
  } else {
    fail(where + ".tolerance",
         "expected \"absolute\", \"relative\" or \"interval\", got \"" + kind + "\"");
  }
  return t;
}

std::string string_at(const nlohmann::json& e, const char* field, const std::string& where) {
  if (!e.contains(field) || !e.at(field).is_string())
    fail(where + "." + field, "expected a string" + (e.contains(field) ? ", got " + json_kind(e.at(field)) : std::string()));
  return e.at(field).get<std::string>();
}

std::vector<Acceptance> acceptances_from(const nlohmann::json& e, const std::string& where) {
  std::vector<Acceptance> out;
  if (!e.contains("accepted")) return out;
  const auto& list = e.at("accepted");
  if (!list.is_array()) fail(where + ".accepted", "expected a list of {reason, time, git_revision, value}, got " + json_kind(list));
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string at = where + ".accepted[" + std::to_string(i) + "]";
    const auto& a = list[i];
    if (!a.is_object()) fail(at, "expected an object {reason, time, git_revision, value}, got " + json_kind(a));
    Acceptance acc;
    acc.reason = string_at(a, "reason", at);
    if (acc.reason.empty()) fail(at + ".reason", "expected the reason the value was accepted, got an empty string");
    acc.time = string_at(a, "time", at);
    acc.git_revision = string_at(a, "git_revision", at);
    acc.value = number_at(a, "value", at);
    if (a.contains("previous_value") && !a.at("previous_value").is_null()) acc.previous_value = number_at(a, "previous_value", at);
    out.push_back(std::move(acc));
  }
  return out;
}

std::optional<EnsembleRecord> ensemble_from(const nlohmann::json& e, const std::string& where) {
  if (!e.contains("ensemble")) return std::nullopt;
  const auto& j = e.at("ensemble");
  const std::string at = where + ".ensemble";
  if (!j.is_object()) fail(at, "expected an object {members, mean, stdev, k, false_failure, gated_rows}, got " + json_kind(j));
  EnsembleRecord r;
  const double members = number_at(j, "members", at), rows = number_at(j, "gated_rows", at);
  if (!(members >= 2) || members != std::floor(members)) fail(at + ".members", "expected an integer >= 2");
  if (!(rows >= 1) || rows != std::floor(rows)) fail(at + ".gated_rows", "expected an integer >= 1");
  r.members = static_cast<int>(members);
  r.gated_rows = static_cast<int>(rows);
  r.mean = number_at(j, "mean", at);
  r.stdev = number_at(j, "stdev", at);
  r.k = number_at(j, "k", at);
  r.false_failure = number_at(j, "false_failure", at);
  if (!(r.stdev >= 0) || !(r.k > 0)) fail(at, "expected stdev >= 0 and k > 0");
  if (!(r.false_failure > 0 && r.false_failure < 1)) fail(at + ".false_failure", "expected a probability in (0, 1)");
  if (j.contains("replaced")) r.replaced = string_at(j, "replaced", at);
  return r;
}

}  // namespace

Tolerance parse_tolerance(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream ss(text);
  for (std::string p; std::getline(ss, p, ':');) parts.push_back(p);
  auto num = [&](const std::string& s) {
    try {
      std::size_t used = 0;
      double v = std::stod(s, &used);
      if (used != s.size()) throw std::invalid_argument(s);
      return v;
    } catch (const std::exception&) {
      throw ReferenceError("tolerance \"" + text + "\": \"" + s + "\" is not a number");
    }
  };
  nlohmann::json e;
  if (parts.size() == 2 && (parts[0] == "absolute" || parts[0] == "relative")) {
    e = {{"tolerance", parts[0]}, {"amount", num(parts[1])}};
  } else if (parts.size() == 3 && parts[0] == "interval") {
    e = {{"tolerance", parts[0]}, {"min", num(parts[1])}, {"max", num(parts[2])}};
  } else {
    throw ReferenceError("tolerance \"" + text +
                         "\": expected absolute:A, relative:R or interval:MIN:MAX");
  }
  return tolerance_from(e, "tolerance \"" + text + "\"");
}

ReferenceMetrics parse_reference(const nlohmann::json& doc, const std::string& source) {
  if (!doc.is_object()) fail(source, "expected a JSON object at the top level");
  ReferenceMetrics ref;
  if (doc.contains("description") && doc.at("description").is_string())
    ref.description = doc.at("description").get<std::string>();
  if (doc.contains("provenance")) ref.provenance = doc.at("provenance");
  if (!doc.contains("metrics") || !doc.at("metrics").is_object())
    fail(source + ": metrics", "expected an object mapping metric names to entries");
  for (const auto& [key, e] : doc.at("metrics").items()) {
    const std::string where = source + ": metrics." + key;
    if (!e.is_object()) fail(where, "expected an object {value, tolerance, ...}, got " + json_kind(e));
    ReferenceEntry entry;
    if (e.contains("value") && !e.at("value").is_null()) {
      if (!e.at("value").is_number())
        fail(where + ".value", "expected a number or null, got " + json_kind(e.at("value")));
      entry.value = e.at("value").get<double>();
      if (!std::isfinite(*entry.value)) fail(where + ".value", "expected a finite number or null");
    }
    entry.tolerance = tolerance_from(e, where);
    if (e.contains("note") && e.at("note").is_string()) entry.note = e.at("note").get<std::string>();
    entry.accepted = acceptances_from(e, where);
    entry.ensemble = ensemble_from(e, where);
    ref.metrics.emplace(key, entry);
  }
  return ref;
}

ReferenceMetrics read_reference(const std::filesystem::path& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec))
    throw ReferenceError(file.string() + ": is a directory; expected a reference file (NAME.json)");
  std::ifstream in(file);
  if (!in) throw ReferenceError(file.string() + ": cannot open the reference file");
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for 1e400
    throw ReferenceError(file.string() + ": not valid JSON: " + e.what());
  }
  try {
    return parse_reference(doc, file.string());
  } catch (const nlohmann::json::exception& e) {
    throw ReferenceError(file.string() + ": " + e.what());
  }
}

nlohmann::json to_json(const ReferenceMetrics& ref) {
  nlohmann::json doc = nlohmann::json::object();
  doc["format"] = "mpapic-reference-metrics/1";
  if (!ref.description.empty()) doc["description"] = ref.description;
  doc["provenance"] = ref.provenance;
  nlohmann::json& m = doc["metrics"] = nlohmann::json::object();
  for (const auto& [key, e] : ref.metrics) {
    nlohmann::json j;
    j["value"] = e.value ? nlohmann::json(*e.value) : nlohmann::json(nullptr);
    j["tolerance"] = to_string(e.tolerance.kind);
    if (e.tolerance.kind == ToleranceKind::interval) {
      j["min"] = e.tolerance.min;
      j["max"] = e.tolerance.max;
    } else {
      j["amount"] = e.tolerance.amount;
    }
    if (!e.note.empty()) j["note"] = e.note;
    for (const auto& a : e.accepted) {
      nlohmann::json r = {{"reason", a.reason}, {"time", a.time}, {"git_revision", a.git_revision}};
      r["previous_value"] = a.previous_value ? nlohmann::json(*a.previous_value) : nlohmann::json(nullptr);
      r["value"] = a.value;
      j["accepted"].push_back(r);
    }
    if (const auto& r = e.ensemble) {
      j["ensemble"] = {{"members", r->members},       {"mean", r->mean},
                       {"stdev", r->stdev},           {"k", r->k},
                       {"false_failure", r->false_failure}, {"gated_rows", r->gated_rows}};
      if (!r->replaced.empty()) j["ensemble"]["replaced"] = r->replaced;
    }
    m[key] = j;
  }
  return doc;
}

void write_reference(const std::filesystem::path& file, const ReferenceMetrics& ref) {
  // Through a temporary and a rename: an interrupted or failed --update leaves the old file.
  write_text_file(file, to_json(ref).dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

}  // namespace mpapic

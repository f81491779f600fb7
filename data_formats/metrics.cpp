#include "data_formats/metrics.hpp"

#include "data_formats/file_write.hpp"
#include "data_formats/json_file.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <exception>
#include <sstream>
#include <stdexcept>

namespace mpapic {
namespace fs = std::filesystem;

std::string csv_number(std::optional<double> v) {
  if (!v || !std::isfinite(*v)) return "";
  char buf[40];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, *v);  // shortest round-trip form
  return std::string(buf, end);
}

nlohmann::json json_number(std::optional<double> v) {
  if (!v || !std::isfinite(*v)) return nullptr;
  return *v;
}

namespace {
// The CSV text is built whole and written through a temporary (file_write.hpp).
struct CsvOut {
  fs::path file;
  std::ostringstream text;
  ~CsvOut() noexcept(false) {
    if (std::uncaught_exceptions() == 0) write_text_file(file, text.str());
  }
  template <class T>
  CsvOut& operator<<(const T& v) {
    text << v;
    return *this;
  }
};
}  // namespace

void write_series_csv(const fs::path& file, const std::vector<std::string>& columns, const std::vector<SeriesRow>& rows) {
  CsvOut out{file, {}};
  out << "run,region,time";
  for (auto& c : columns) out << "," << c;
  out << "\n";
  for (auto& r : rows) {
    out << r.run << "," << r.region << "," << csv_number(r.time);
    for (auto& v : r.values) out << "," << csv_number(v);
    out << "\n";
  }
}

void write_spectra_csv(const fs::path& file, const std::vector<SpectrumRow>& rows) {
  CsvOut out{file, {}};
  out << "run,region,kind,signal,time,k,energy\n";
  for (auto& r : rows)
    out << r.run << "," << r.region << "," << r.kind << "," << r.signal << "," << csv_number(r.time) << "," << csv_number(r.k) << ","
        << csv_number(r.energy) << "\n";
}

void write_pdf_csv(const fs::path& file, const std::vector<PdfRow>& rows) {
  CsvOut out{file, {}};
  out << "run,region,kind,signal,time,bin_center,density\n";
  for (auto& r : rows) out << r.run << "," << r.region << "," << r.kind << "," << r.signal << "," << csv_number(r.time) << "," << csv_number(r.bin_center) << "," << csv_number(r.density) << "\n";
}

nlohmann::json read_metrics_json(const fs::path& file) {
  nlohmann::json j = read_json_file(file);
  auto got = [&](const char* key) { return j.contains(key) ? ", got " + j[key].dump() : ", got nothing"; };
  if (!j.is_object()) throw std::runtime_error(file.string() + ": expected a JSON object");
  if (!j.contains("schema") || !j["schema"].is_string() || j["schema"].get<std::string>() != metrics_schema)
    throw std::runtime_error(file.string() + ": schema: expected \"" + std::string(metrics_schema) + "\"" + got("schema"));
  // An integer, not a number that truncates to one (1.5 or 2.0000001 are not versions).
  const nlohmann::json* v = j.contains("schema_version") ? &j["schema_version"] : nullptr;
  if (!v || !v->is_number_integer() || v->get<long long>() != metrics_schema_version)
    throw std::runtime_error(file.string() + ": schema_version: expected the integer " + std::to_string(metrics_schema_version) +
                             got("schema_version"));
  if (!j.contains("metrics") || !j["metrics"].is_object())
    throw std::runtime_error(file.string() + ": metrics: expected an object");
  return j;
}

std::map<std::string, double> flat_metrics(const nlohmann::json& doc) {
  std::map<std::string, double> m;
  for (auto& [k, v] : doc.at("metrics").items())
    if (v.is_number()) m[k] = v.get<double>();
  return m;
}

std::pair<std::string, std::string> split_metric_key(const std::string& key) {
  auto dot = key.rfind('.');
  if (dot == std::string::npos) return {"", key};
  return {key.substr(0, dot), key.substr(dot + 1)};
}

}  // namespace mpapic

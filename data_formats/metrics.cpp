#include "data_formats/metrics.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace mpapic {
namespace fs = std::filesystem;

std::string csv_number(std::optional<double> v) {
  if (!v || !std::isfinite(*v)) return "";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", *v);
  return buf;
}

nlohmann::json json_number(std::optional<double> v) {
  if (!v || !std::isfinite(*v)) return nullptr;
  return *v;
}

namespace {
std::ofstream open_out(const fs::path& file) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error(file.string() + ": cannot write");
  return out;
}
std::string time_cell(std::optional<double> t) { return t ? csv_number(t) : "mean"; }
}  // namespace

void write_json_file(const nlohmann::json& j, const fs::path& file) {
  auto out = open_out(file);
  out << j.dump(2) << "\n";
  if (!out) throw std::runtime_error(file.string() + ": write failed");
}

void write_series_csv(const fs::path& file, const std::vector<std::string>& columns, const std::vector<SeriesRow>& rows) {
  auto out = open_out(file);
  out << "run,time";
  for (auto& c : columns) out << "," << c;
  out << "\n";
  for (auto& r : rows) {
    out << r.run << "," << csv_number(r.time);
    for (auto& v : r.values) out << "," << csv_number(v);
    out << "\n";
  }
}

void write_spectra_csv(const fs::path& file, const std::vector<SpectrumRow>& rows) {
  auto out = open_out(file);
  out << "run,kind,signal,time,k,energy\n";
  for (auto& r : rows)
    out << r.run << "," << r.kind << "," << r.signal << "," << time_cell(r.time) << "," << csv_number(r.k) << ","
        << csv_number(r.energy) << "\n";
}

void write_pdf_csv(const fs::path& file, const std::vector<PdfRow>& rows) {
  auto out = open_out(file);
  out << "run,time,bin_center,density\n";
  for (auto& r : rows) out << r.run << "," << time_cell(r.time) << "," << csv_number(r.bin_center) << "," << csv_number(r.density) << "\n";
}

nlohmann::json read_metrics_json(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    throw std::runtime_error(file.string() + ": not JSON: " + e.what());
  }
  if (!j.is_object() || j.value("schema", "") != metrics_schema)
    throw std::runtime_error(file.string() + ": schema: expected \"" + std::string(metrics_schema) + "\"");
  if (j.value("schema_version", 0) != metrics_schema_version)
    throw std::runtime_error(file.string() + ": schema_version: expected " + std::to_string(metrics_schema_version));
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

namespace {
// The first of `names` present in `o` as a number.
std::optional<double> number_of(const nlohmann::json& o, std::initializer_list<const char*> names) {
  if (!o.is_object()) return std::nullopt;
  for (auto n : names)
    if (o.contains(n) && o[n].is_number()) return o[n].get<double>();
  return std::nullopt;
}
}  // namespace

nlohmann::json energy_budget_from_run_json(const nlohmann::json& rj) {
  if (!rj.is_object()) return nullptr;
  // The per-output list: "outputs" (run_json.md), or an older name.
  const nlohmann::json* list = nullptr;
  for (auto key : {"outputs", "energy_budget", "budget", "frames"})
    if (rj.contains(key) && rj[key].is_array()) {
      list = &rj[key];
      break;
    }
  if (!list || list->empty()) return nullptr;
  nlohmann::json b;
  b["source"] = "run.json";
  b["outputs"] = list->size();
  nlohmann::json per = nlohmann::json::array();
  std::optional<double> inj_sum, exch_sum;
  for (auto& e : *list) {
    auto ke = number_of(e, {"kinetic_energy", "ke"});
    auto me = number_of(e, {"microrotation_energy", "me"});
    auto inj = number_of(e, {"injected_predicted", "predicted_injection", "injection_predicted", "micropolar_injection"});
    nlohmann::json phases = nullptr;
    for (auto key : {"phase_change", "measured_change", "phases", "energy_change"})
      if (e.contains(key) && e[key].is_object()) phases = e[key];
    auto exch = phases.is_object() ? number_of(phases, {"exchange", "micropolar"}) : std::nullopt;
    if (inj) inj_sum = inj_sum.value_or(0) + *inj;
    if (exch) exch_sum = exch_sum.value_or(0) + *exch;
    per.push_back({{"time", json_number(number_of(e, {"time", "t"}))},
                   {"kinetic_energy", json_number(ke)},
                   {"microrotation_energy", json_number(me)},
                   {"injected_predicted", json_number(inj)},
                   {"phase_change", phases}});
  }
  auto first = per.front(), last = per.back();
  auto num = [](const nlohmann::json& v) { return v.is_number() ? std::optional<double>(v.get<double>()) : std::nullopt; };
  b["kinetic_energy_start"] = first["kinetic_energy"];
  b["kinetic_energy_end"] = last["kinetic_energy"];
  b["microrotation_energy_end"] = last["microrotation_energy"];
  // Cumulative totals, when run.json gives them, take precedence over summing per output.
  auto cum_inj = number_of(rj, {"injected_predicted_total", "predicted_injection_total"});
  auto cum_exch = number_of(rj, {"exchange_change_measured_total", "measured_exchange_change_total"});
  b["injected_predicted"] = json_number(cum_inj ? cum_inj : inj_sum);
  b["exchange_change_measured"] = json_number(cum_exch ? cum_exch : exch_sum);
  auto e0 = num(first["kinetic_energy"]), e1 = num(last["kinetic_energy"]);
  auto m0 = num(first["microrotation_energy"]), m1 = num(last["microrotation_energy"]);
  b["total_change_measured"] = (e0 && e1) ? json_number(*e1 - *e0 + m1.value_or(0) - m0.value_or(0)) : nlohmann::json(nullptr);
  b["per_output"] = per;
  return b;
}

}  // namespace mpapic

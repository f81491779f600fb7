#include "data_formats/metrics.hpp"

#include "data_formats/json_file.hpp"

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
  nlohmann::json j = read_json_file(file);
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

nlohmann::json energy_budget_from_run_json(const nlohmann::json& rj, double volume) {
  if (!rj.is_object() || !(volume > 0)) return nullptr;
  // The per-output list: "frames" (solver/run_loop.cpp, data_formats/run_json.md).
  const nlohmann::json* list = nullptr;
  for (auto key : {"frames", "outputs"})
    if (rj.contains(key) && rj[key].is_array()) {
      list = &rj[key];
      break;
    }
  if (!list || list->empty()) return nullptr;
  // run.json holds domain integrals and running totals since the start; we divide by the
  // fluid volume (energy per unit mass, comparable with FRAME kinetic_energy) and keep
  // running totals relative to the first output.
  auto scaled = [volume](std::optional<double> v) { return v ? std::optional<double>(*v / volume) : std::nullopt; };
  const nlohmann::json& first = list->front();
  auto base = [&](std::initializer_list<const char*> names) { return scaled(number_of(first, names)).value_or(0.0); };
  const double inj0 = base({"injection"}), dis0 = base({"dissipation"}), pred0 = base({"predicted_exchange_change"});
  std::map<std::string, double> phase0;
  if (first.contains("measured_change") && first["measured_change"].is_object())
    for (auto& [k, v] : first["measured_change"].items())
      if (v.is_number()) phase0[k] = v.get<double>() / volume;
  nlohmann::json per = nlohmann::json::array();
  for (auto& e : *list) {
    auto minus = [](std::optional<double> v, double b) { return v ? std::optional<double>(*v - b) : std::nullopt; };
    nlohmann::json phases = nullptr;
    if (e.contains("measured_change") && e["measured_change"].is_object()) {
      phases = nlohmann::json::object();
      for (auto& [k, v] : e["measured_change"].items())
        if (v.is_number()) phases[k] = v.get<double>() / volume - phase0[k];
    }
    per.push_back({{"time", json_number(number_of(e, {"time"}))},
                   {"kinetic_energy", json_number(scaled(number_of(e, {"kinetic_energy"})))},
                   {"microrotation_energy", json_number(scaled(number_of(e, {"microrotation_energy"})))},
                   {"injected_predicted", json_number(minus(scaled(number_of(e, {"injection"})), inj0))},
                   {"dissipated_predicted", json_number(minus(scaled(number_of(e, {"dissipation"})), dis0))},
                   {"exchange_change_predicted", json_number(minus(scaled(number_of(e, {"predicted_exchange_change"})), pred0))},
                   {"phase_change", phases}});
  }
  const nlohmann::json &f = per.front(), &l = per.back();
  auto num = [](const nlohmann::json& v) { return v.is_number() ? std::optional<double>(v.get<double>()) : std::nullopt; };
  nlohmann::json b;
  b["source"] = "run.json";
  b["normalisation"] = "run.json domain integrals divided by the fluid volume (fluid cells * h^dim)";
  b["fluid_volume"] = volume;
  b["outputs"] = per.size();
  b["kinetic_energy_start"] = f["kinetic_energy"];
  b["kinetic_energy_end"] = l["kinetic_energy"];
  b["microrotation_energy_end"] = l["microrotation_energy"];
  b["injected_predicted"] = l["injected_predicted"];
  b["dissipated_predicted"] = l["dissipated_predicted"];
  b["exchange_change_predicted"] = l["exchange_change_predicted"];
  b["exchange_change_measured"] = l["phase_change"].is_object() && l["phase_change"].contains("exchange") ? l["phase_change"]["exchange"] : nlohmann::json(nullptr);
  auto e0 = num(f["kinetic_energy"]), e1 = num(l["kinetic_energy"]);
  auto m0 = num(f["microrotation_energy"]), m1 = num(l["microrotation_energy"]);
  b["total_change_measured"] = (e0 && e1) ? json_number(*e1 - *e0 + m1.value_or(0) - m0.value_or(0)) : nlohmann::json(nullptr);
  b["per_output"] = per;
  return b;
}

}  // namespace mpapic

#include "compare/energy_budget.hpp"

#include <map>
#include <optional>
#include <string>

#include "data_formats/metrics.hpp"

namespace mpapic::compare {
using nlohmann::json;

namespace {
std::optional<double> number_at(const json& o, const char* key) {
  if (o.is_object() && o.contains(key) && o[key].is_number()) return o[key].get<double>();
  return std::nullopt;
}
// The running totals run.json keeps since t = 0 (solver/run_loop.cpp).
constexpr const char* totals[] = {"injection", "dissipation", "predicted_exchange_change"};
}  // namespace

json energy_budget(const json& rj, double volume) {
  if (!rj.is_object() || !(volume > 0) || !rj.contains("frames") || !rj["frames"].is_array() || rj["frames"].empty())
    return nullptr;
  const json& list = rj["frames"];
  auto scaled = [volume](std::optional<double> v) { return v ? std::optional<double>(*v / volume) : std::nullopt; };
  const json& first = list.front();
  std::map<std::string, double> base;
  for (auto k : totals) base[k] = scaled(number_at(first, k)).value_or(0.0);
  std::map<std::string, double> phase0;
  if (first.contains("measured_change") && first["measured_change"].is_object())
    for (auto& [k, v] : first["measured_change"].items())
      if (v.is_number()) phase0[k] = v.get<double>() / volume;

  json per = json::array();
  for (const json& e : list) {
    json o;
    o["time"] = json_number(number_at(e, "time"));
    o["kinetic_energy"] = json_number(scaled(number_at(e, "kinetic_energy")));
    o["microrotation_energy"] = json_number(scaled(number_at(e, "microrotation_energy")));
    for (auto k : totals) {
      auto v = scaled(number_at(e, k));
      o[k] = json_number(v ? std::optional<double>(*v - base[k]) : std::nullopt);
    }
    o["measured_change"] = nullptr;
    if (e.contains("measured_change") && e["measured_change"].is_object()) {
      o["measured_change"] = json::object();
      for (auto& [k, v] : e["measured_change"].items())
        if (v.is_number()) o["measured_change"][k] = v.get<double>() / volume - phase0[k];
    }
    per.push_back(o);
  }
  const json &f = per.front(), &l = per.back();
  json b;
  b["source"] = "run.json";
  b["normalisation"] = "run.json domain integrals divided by the fluid volume (fluid cells * h^dim)";
  b["fluid_volume"] = volume;
  b["outputs"] = per.size();
  b["kinetic_energy_start"] = f["kinetic_energy"];
  b["kinetic_energy_end"] = l["kinetic_energy"];
  b["microrotation_energy_end"] = l["microrotation_energy"];
  for (auto k : totals) b[k] = l[k];
  b["measured_change"] = l["measured_change"];
  auto e0 = number_at(f, "kinetic_energy"), e1 = number_at(l, "kinetic_energy");
  auto m0 = number_at(f, "microrotation_energy"), m1 = number_at(l, "microrotation_energy");
  b["total_change"] = (e0 && e1) ? json_number(*e1 - *e0 + m1.value_or(0) - m0.value_or(0)) : json(nullptr);
  b["per_output"] = per;
  return b;
}

}  // namespace mpapic::compare

#include "compare/convergence.hpp"

#include <cmath>
#include <functional>
#include <set>

#include "data_formats/metrics.hpp"

namespace mpapic::compare {
using nlohmann::json;

ConvergenceEstimate grid_convergence(const std::vector<double>& v, double r) {
  ConvergenceEstimate e;
  if (v.size() < 3) {
    e.behaviour = "too few levels";
    return e;
  }
  const double f3 = v[v.size() - 3], f2 = v[v.size() - 2], f1 = v[v.size() - 1];
  const double d21 = f2 - f1, d32 = f3 - f2;
  const double scale = std::max({std::abs(f1), std::abs(f2), std::abs(f3), 1e-300});
  if (std::abs(d21) <= 1e-12 * scale && std::abs(d32) <= 1e-12 * scale) {
    e.behaviour = "converged";
    e.order = std::nullopt, e.richardson = f1, e.gci_fine = 0.0;
    return e;
  }
  if (d21 == 0 || d32 / d21 <= 0) {
    e.behaviour = "oscillatory";
    return e;
  }
  const double p = std::log(d32 / d21) / std::log(r);
  if (!(p > 0)) {
    e.behaviour = "diverging";  // the differences grow with refinement
    return e;
  }
  e.behaviour = "monotone";
  e.order = p;
  const double rp = std::pow(r, p);
  e.richardson = f1 + (f1 - f2) / (rp - 1);
  if (f1 != 0) e.gci_fine = 1.25 * std::abs((f1 - f2) / f1) / (rp - 1);
  return e;
}

json convergence_table(const json& levels, double r) {
  json rows = json::array();
  if (!levels.is_array() || levels.empty()) return rows;
  std::set<std::string> keys;
  for (auto& [k, v] : levels[0]["metrics"].items())
    if (v.is_number()) keys.insert(k);
  for (const std::string& k : keys) {
    std::vector<double> values;
    for (auto& l : levels) {
      const json& m = l["metrics"];
      if (!m.contains(k) || !m[k].is_number()) break;
      values.push_back(m[k].get<double>());
    }
    if (values.size() != levels.size()) continue;
    auto [label, metric] = split_metric_key(k);
    const ConvergenceEstimate e = grid_convergence(values, r);
    rows.push_back({{"metric", k}, {"run", label}, {"quantity", metric}, {"values", values}, {"behaviour", e.behaviour},
                    {"order", json_number(e.order)}, {"richardson", json_number(e.richardson)},
                    {"gci_fine", json_number(e.gci_fine)}});
  }
  return rows;
}

}  // namespace mpapic::compare

namespace mpapic::compare {

json distance_table(const json& levels, const std::string& ref, double r) {
  json rows = json::array();
  if (!levels.is_array() || levels.empty()) return rows;
  auto num = [](const json& m, const std::string& k) -> std::optional<double> {
    if (m.contains(k) && m[k].is_number()) return m[k].get<double>();
    return std::nullopt;
  };
  std::set<std::string> tests;
  for (auto& [k, v] : levels[0]["metrics"].items()) {
    auto [label, metric] = split_metric_key(k);
    if (metric == "error_velocity_l2_rel" && label != ref) tests.insert(label);
  }
  struct Distance {
    const char* name;
    std::function<std::optional<double>(const json&, const std::string&)> of;
  };
  auto direct = [&](std::string key) {
    return [key, &num](const json& m, const std::string& l) { return num(m, l + "." + key); };
  };
  auto relative = [&](std::string key) {
    return [key, &num, &ref](const json& m, const std::string& l) -> std::optional<double> {
      auto a = num(m, l + "." + key), b = num(m, ref + "." + key);
      if (!a || !b || *b == 0) return std::nullopt;
      return std::abs(*a / *b - 1);
    };
  };
  const std::vector<Distance> distances = {
      {"velocity L2, relative", direct("error_velocity_l2_rel")},
      {"vorticity L2, relative", direct("error_vorticity_l2_rel")},
      {"bulk velocity L2, relative", direct("bulk_error_velocity_l2_rel")},
      {"bulk vorticity L2, relative", direct("bulk_error_vorticity_l2_rel")},
      {"bulk kinetic energy |test/ref - 1|", relative("bulk_kinetic_energy")},
      {"bulk enstrophy |test/ref - 1|", relative("bulk_enstrophy")},
      {"final kinetic energy |test/ref - 1|", relative("final_kinetic_energy")},
  };
  for (const std::string& t : tests)
    for (const Distance& d : distances) {
      json values = json::array(), orders = json::array();
      bool shrinks = true, complete = true;
      std::optional<double> prev;
      for (auto& l : levels) {
        auto v = d.of(l["metrics"], t);
        values.push_back(json_number(v));
        if (!v) complete = false;
        if (prev && v) {
          orders.push_back(*v > 0 && *prev > 0 ? json(std::log(*prev / *v) / std::log(r)) : json(nullptr));
          shrinks = shrinks && *v < *prev;
        }
        prev = v;
      }
      rows.push_back({{"run", t}, {"distance", d.name}, {"values", values}, {"orders", orders},
                      {"shrinks", complete ? json(shrinks) : json(nullptr)}});
    }
  return rows;
}

}  // namespace mpapic::compare

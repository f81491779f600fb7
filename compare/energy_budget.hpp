#pragma once
// The energy budget of an APIC run, from the per-output records of its run.json
// (data_formats/run_json.md), in the run.json's own names from there to the report:
// injection, dissipation, predicted_exchange_change, measured_change.<phase>, plus
// total_change (measured: kinetic + microrotation energy, end minus start).
// Shape: BUDGET in data_formats/metrics.md.

#include <nlohmann/json.hpp>

namespace mpapic::compare {

// Energies and running totals divided by `fluid_volume` (energy per unit mass, comparable
// with the compare statistics), running totals relative to the first output. Keys absent
// from run.json are null; null without per-output records.
nlohmann::json energy_budget(const nlohmann::json& run_json, double fluid_volume);

}  // namespace mpapic::compare

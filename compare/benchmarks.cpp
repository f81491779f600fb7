#include "compare/benchmarks.hpp"

#include <algorithm>

#include "compare/compare_runs.hpp"
#include "compare/spectra.hpp"
#include "data_formats/time_series_csv.hpp"

namespace mpapic::compare {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
TimeSeriesTable read_table(const fs::path& f) {
  try {
    return read_time_series_csv(f);
  } catch (const std::exception& e) {
    throw InputError(e.what());
  }
}
}  // namespace

json benchmark_of(const fs::path& dir, const Case& c, double from, const std::string& label, std::vector<SpectrumRow>& rows) {
  if (!fs::exists(dir / "forces.csv")) return nullptr;
  TimeSeriesTable t = read_table(dir / "forces.csv");
  for (auto& ob : c.obstacles) {
    auto* cd = t.find(ob.name + "_cd");
    auto* cl = t.find(ob.name + "_cl");
    if (!cd || !cl) continue;
    std::vector<double> tt, d, l;
    for (std::size_t i = 0; i < t.time.size(); ++i)
      if (t.time[i] >= from) tt.push_back(t.time[i]), d.push_back((*cd)[i]), l.push_back((*cl)[i]);
    if (tt.size() < 2) return nullptr;
    json b;
    b["obstacle"] = ob.name;
    b["from"] = tt.front();
    b["to"] = tt.back();
    b["samples"] = tt.size();
    double sum = 0;
    for (double x : d) sum += x;
    b["cd_mean"] = sum / d.size();
    b["cd_max"] = *std::max_element(d.begin(), d.end());
    double lmax = *std::max_element(l.begin(), l.end()), lmin = *std::min_element(l.begin(), l.end());
    b["cl_max"] = lmax;
    b["cl_min"] = lmin;
    b["cl_amplitude"] = 0.5 * (lmax - lmin);
    b["lift_frequency"] = nullptr;
    b["strouhal"] = nullptr;
    if (tt.size() >= 8 && lmax > lmin) {
      Spectrum psd = temporal_spectrum(tt, l);
      double fpk = peak_frequency(psd);
      b["lift_frequency"] = fpk;
      b["strouhal"] = fpk * ob.reference_length / ob.reference_velocity;
      for (std::size_t i = 0; i < psd.k.size(); ++i) rows.push_back({label, "temporal", ob.name + "_cl", std::nullopt, psd.k[i], psd.E[i]});
    }
    return b;
  }
  return nullptr;
}

json probes_of(const fs::path& dir, const Case& c, double from, const std::string& label, std::vector<SpectrumRow>& rows) {
  json out = json::object();
  if (!fs::exists(dir / "probes.csv")) return out;
  TimeSeriesTable t = read_table(dir / "probes.csv");
  for (std::size_t col = 0; col < t.columns.size(); ++col) {
    std::vector<double> tt, s;
    for (std::size_t i = 0; i < t.time.size(); ++i)
      if (t.time[i] >= from) tt.push_back(t.time[i]), s.push_back(t.values[col][i]);
    if (tt.size() < 8 || !(tt.back() > tt.front())) continue;
    auto [mn, mx] = std::minmax_element(s.begin(), s.end());
    if (!(*mx > *mn)) continue;
    Spectrum psd = temporal_spectrum(tt, s);
    double fpk = peak_frequency(psd);
    json p;
    p["peak_frequency"] = fpk;
    p["strouhal"] = c.obstacles.empty() ? json(nullptr)
                                        : json(fpk * c.obstacles[0].reference_length / c.obstacles[0].reference_velocity);
    out[t.columns[col]] = p;
    for (std::size_t i = 0; i < psd.k.size(); ++i) rows.push_back({label, "temporal", t.columns[col], std::nullopt, psd.k[i], psd.E[i]});
  }
  return out;
}

}  // namespace mpapic::compare

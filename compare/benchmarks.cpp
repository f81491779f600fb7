#include "compare/benchmarks.hpp"

#include <algorithm>
#include <iostream>
#include <limits>

#include "compare/run_inputs.hpp"
#include "compare/spectra.hpp"
#include "data_formats/time_series_csv.hpp"

namespace mpapic::compare {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
TimeSeriesTable read_table(const fs::path& f) {
  TimeSeriesTable t = reading(f, [&] { return read_time_series_csv(f); });
  if (!t.warning.empty()) std::cerr << "warning: " << t.warning << "\n";
  return t;
}
}  // namespace

PeakTest dominant_peak(const Spectrum& psd, double duration) {
  PeakTest p;
  p.frequency = peak_frequency(psd);
  std::vector<double> e;
  double top = 0;
  for (std::size_t i = 1; i < psd.E.size(); ++i) e.push_back(psd.E[i]), top = std::max(top, psd.E[i]);
  if (e.empty() || !(top > 0)) {
    p.why_not = "the signal is constant";
    return p;
  }
  std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
  const double median = e[e.size() / 2];
  p.contrast = median > 0 ? top / median : std::numeric_limits<double>::infinity();
  p.periods = p.frequency * duration;
  char buf[200];
  if (p.periods < min_periods) {
    std::snprintf(buf, sizeof buf, "the window (%.3g time units) holds %.2g periods of the highest PSD bin (f = %.3g); %.0f are needed",
                  duration, p.periods, p.frequency, min_periods);
    p.why_not = buf;
  } else if (*p.contrast < min_contrast) {
    std::snprintf(buf, sizeof buf, "no dominant frequency: the highest PSD bin (f = %.3g) is %.2g times the median bin; %.0f is needed",
                  p.frequency, *p.contrast, min_contrast);
    p.why_not = buf;
  }
  p.clear = p.why_not.empty();
  return p;
}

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
      const PeakTest pk = dominant_peak(psd, tt.back() - tt.front());
      b["peak_contrast"] = json_number(pk.contrast);
      if (pk.clear) {
        b["lift_frequency"] = pk.frequency;
        b["strouhal"] = pk.frequency * ob.reference_length / ob.reference_velocity;
      } else {
        b["strouhal_note"] = pk.why_not;
      }
      for (std::size_t i = 0; i < psd.k.size(); ++i) rows.push_back({label, "whole", "temporal", ob.name + "_cl", std::nullopt, psd.k[i], psd.E[i]});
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
    const PeakTest pk = dominant_peak(psd, tt.back() - tt.front());
    json p = {{"peak_frequency", nullptr}, {"strouhal", nullptr}, {"peak_contrast", json_number(pk.contrast)}};
    if (pk.clear) {
      p["peak_frequency"] = pk.frequency;
      if (!c.obstacles.empty()) p["strouhal"] = pk.frequency * c.obstacles[0].reference_length / c.obstacles[0].reference_velocity;
    } else {
      p["note"] = pk.why_not;
    }
    out[t.columns[col]] = p;
    for (std::size_t i = 0; i < psd.k.size(); ++i) rows.push_back({label, "whole", "temporal", t.columns[col], std::nullopt, psd.k[i], psd.E[i]});
  }
  return out;
}

}  // namespace mpapic::compare

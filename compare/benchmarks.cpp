#include "compare/benchmarks.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "compare/force_statistics.hpp"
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
  const fs::path file = dir / "forces.csv";
  if (!fs::exists(file)) return nullptr;
  TimeSeriesTable t = read_table(file);
  for (auto& ob : c.obstacles) {
    if (!t.find(ob.name + "_cd") || !t.find(ob.name + "_cl")) continue;
    if (std::count_if(t.time.begin(), t.time.end(), [&](double x) { return x >= from; }) < 4) return nullptr;
    ForceStatisticsOptions o;
    o.obstacle = ob.name;
    o.from = from;
    o.scale = ForceScale{ob.reference_velocity, ob.reference_length, "the case's obstacle.reference"};
    const ForceStatistics s = force_statistics(t, file, o);
    if (s.lift_spectrum)
      for (std::size_t i = 0; i < s.lift_spectrum->k.size(); ++i)
        rows.push_back({label, "whole", "temporal", ob.name + "_cl", std::nullopt, s.lift_spectrum->k[i], s.lift_spectrum->E[i]});
    return force_statistics_json(s, false);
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
    json p = {{"peak_frequency", nullptr}, {"strouhal", nullptr}, {"peak_contrast", json_number(pk.contrast)},
              {"psd_floor", nullptr}, {"psd_floor_ratio", nullptr}};
    if (pk.clear) {
      p["peak_frequency"] = pk.frequency;
      if (!c.obstacles.empty()) p["strouhal"] = pk.frequency * c.obstacles[0].reference_length / c.obstacles[0].reference_velocity;
      // The floor above the probe's own third harmonic, as the lift's (force_statistics.hpp).
      if (auto f = noise_floor(kaiser_periodogram(tt, s), pk.frequency, default_psd_fmax)) {
        p["psd_floor"] = f->median;
        p["psd_floor_ratio"] = json_number(f->ratio);
        p["psd_floor_band"] = {f->f_from, f->f_to};
      }
    } else {
      p["note"] = pk.why_not;
    }
    out[t.columns[col]] = p;
    for (std::size_t i = 0; i < psd.k.size(); ++i) rows.push_back({label, "whole", "temporal", t.columns[col], std::nullopt, psd.k[i], psd.E[i]});
  }
  return out;
}

DecayCurve parse_decay_csv(const std::string& text, const std::string& name) {
  DecayCurve c;
  std::istringstream in(text);
  std::string line;
  bool header = false;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty() || line[0] == '#') continue;
    auto bad = [&](const std::string& what) {
      return std::runtime_error(name + ":" + std::to_string(n) + ": expected " + what + ", got \"" + line + "\"");
    };
    if (!header) {
      if (line != "time,kinetic_energy,dissipation,enstrophy") throw bad("the header time,kinetic_energy,dissipation,enstrophy");
      header = true;
      continue;
    }
    double v[4];
    std::istringstream row(line);
    for (int k = 0; k < 4; ++k) {
      std::string cell;
      if (!std::getline(row, cell, k < 3 ? ',' : '\n')) throw bad("4 numbers");
      std::size_t used = 0;
      try {
        v[k] = std::stod(cell, &used);
      } catch (const std::exception&) {
        throw bad("4 numbers");
      }
      if (used != cell.size() || !std::isfinite(v[k])) throw bad("4 finite numbers");
    }
    if (!c.time.empty() && !(v[0] > c.time.back())) throw bad("times increasing");
    c.time.push_back(v[0]), c.kinetic_energy.push_back(v[1]), c.dissipation.push_back(v[2]), c.enstrophy.push_back(v[3]);
  }
  if (c.time.size() < 3) throw std::runtime_error(name + ": expected at least 3 rows of time,kinetic_energy,dissipation,enstrophy");
  return c;
}

const DecayCurve& taylor_green_re1600_dns() {
  static const DecayCurve dns = parse_decay_csv(
#include "tgv_re1600_dns.inc"
      , "tests/reference/tgv_re1600_dns.csv");
  return dns;
}

std::vector<double> time_derivative(const std::vector<double>& t, const std::vector<double>& f) {
  const std::size_t n = t.size();
  std::vector<double> d(n);
  if (n < 2) return {};
  if (n == 2) {
    d[0] = d[1] = (f[1] - f[0]) / (t[1] - t[0]);
    return d;
  }
  // Derivative at t[j] of the parabola through samples i, i+1, i+2 (j one of them).
  auto three = [&](std::size_t i, std::size_t j) {
    const double t0 = t[i], t1 = t[i + 1], t2 = t[i + 2], x = t[j];
    return f[i] * ((x - t1) + (x - t2)) / ((t0 - t1) * (t0 - t2)) + f[i + 1] * ((x - t0) + (x - t2)) / ((t1 - t0) * (t1 - t2)) +
           f[i + 2] * ((x - t0) + (x - t1)) / ((t2 - t0) * (t2 - t1));
  };
  d[0] = three(0, 0);
  for (std::size_t j = 1; j + 1 < n; ++j) d[j] = three(j - 1, j);
  d[n - 1] = three(n - 3, n - 1);
  return d;
}

Peak peak_of(const std::vector<double>& t, const std::vector<double>& f) {
  if (f.empty()) return {std::nan(""), std::nan("")};
  const std::size_t i = std::size_t(std::max_element(f.begin(), f.end()) - f.begin());
  Peak p{t[i], f[i]};
  if (i == 0 || i + 1 == f.size()) return p;
  const double t0 = t[i - 1], t1 = t[i], t2 = t[i + 1];
  const double s01 = (f[i] - f[i - 1]) / (t1 - t0), s12 = (f[i + 1] - f[i]) / (t2 - t1);
  const double a = (s12 - s01) / (t2 - t0);  // f = f0 + s01 (x - t0) + a (x - t0)(x - t1)
  if (!(a < 0)) return p;
  const double x = 0.5 * (t0 + t1 - s01 / a);
  if (x < t0 || x > t2) return p;
  return {x, f[i - 1] + s01 * (x - t0) + a * (x - t0) * (x - t1)};
}

double interpolate(const std::vector<double>& t, const std::vector<double>& f, double x) {
  if (x <= t.front()) return f.front();
  if (x >= t.back()) return f.back();
  const std::size_t j = std::size_t(std::upper_bound(t.begin(), t.end(), x) - t.begin());
  const double w = (x - t[j - 1]) / (t[j] - t[j - 1]);
  return (1 - w) * f[j - 1] + w * f[j];
}

namespace {
json peak_json(const Peak& p) { return {{"time", json_number(p.time)}, {"value", json_number(p.value)}}; }

// sqrt(sum (a - ref(t))^2 / sum ref(t)^2) over the samples, and max |a - ref| / max |ref|.
std::pair<double, double> relative_errors(const std::vector<double>& t, const std::vector<double>& a, const std::vector<double>& rt,
                                          const std::vector<double>& rf) {
  double num = 0, den = 0, worst = 0, top = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double r = interpolate(rt, rf, t[i]);
    num += (a[i] - r) * (a[i] - r), den += r * r;
    worst = std::max(worst, std::abs(a[i] - r)), top = std::max(top, std::abs(r));
  }
  return {std::sqrt(num / den), worst / top};
}

// Why the case is not the DNS's, or "" when it is.
std::string unlike_the_dns(const Case& c) {
  char buf[240];
  const double re = c.fluid.nu > 0 ? c.initial.velocity / c.fluid.nu : std::numeric_limits<double>::infinity();
  if (!(std::abs(re / 1600 - 1) < 1e-6)) {
    std::snprintf(buf, sizeof buf, "Re = velocity / nu = %.6g, the DNS is at 1600", re);
    return buf;
  }
  // The periodic cube, or its symmetry cell [0, pi]^3 with free-slip (mirror) planes, which
  // holds the same flow per unit volume (cases/taylor_green_3d_re1600_octant.toml).
  auto cube = [&](int a) {
    return std::abs(c.domain.size[a] / (2 * std::numbers::pi) - 1) <= 1e-9 && c.domain.boundary[2 * a] == SideType::periodic;
  };
  auto mirror_cell = [&](int a) {
    const double k = c.domain.origin[a] / std::numbers::pi;  // mirror planes at multiples of pi
    return std::abs(c.domain.size[a] / std::numbers::pi - 1) <= 1e-9 && std::abs(k - std::round(k)) <= 1e-9 &&
           c.domain.boundary[2 * a] == SideType::free_slip && c.domain.boundary[2 * a + 1] == SideType::free_slip;
  };
  for (int a = 0; a < 3; ++a)
    if (!cube(a) && !mirror_cell(a)) {
      std::snprintf(buf, sizeof buf,
                    "the DNS is on the periodic cube [0, 2 pi]^3 (or its free-slip symmetry cell [0, pi]^3); axis %d has "
                    "size %.6g",
                    a, c.domain.size[a]);
      return buf;
    }
  return "";
}
}  // namespace

json dissipation_of(const std::vector<double>& t_all, const std::vector<double>& E_all, const std::vector<double>& Z_all,
                    const Case& c) {
  if (c.initial.type != InitialType::taylor_green_vortex) return nullptr;
  std::vector<double> t, E, Z;
  for (std::size_t i = 0; i < t_all.size(); ++i)
    if (std::isfinite(E_all[i]) && std::isfinite(Z_all[i])) t.push_back(t_all[i]), E.push_back(E_all[i]), Z.push_back(Z_all[i]);
  if (t.size() < 3) return nullptr;
  std::vector<double> eps = time_derivative(t, E), eps_z(t.size());
  for (double& x : eps) x = -x;
  const double nu = c.fluid.nu;
  for (std::size_t i = 0; i < t.size(); ++i) eps_z[i] = 2 * nu * Z[i];
  json d;
  d["nu"] = nu;
  d["time"] = t;
  d["kinetic_energy"] = E;
  d["dissipation"] = eps;
  d["enstrophy_dissipation"] = eps_z;
  d["peak"] = peak_json(peak_of(t, eps));
  d["enstrophy_peak"] = peak_json(peak_of(t, eps_z));
  const std::string why = unlike_the_dns(c);
  if (!why.empty()) {
    d["reference"] = nullptr;
    d["reference_note"] = why;
    return d;
  }
  const DecayCurve& dns = taylor_green_re1600_dns();
  std::vector<double> tw, Ew, ew, zw;  // the frames inside the DNS's time range
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] >= dns.time.front() - 1e-9 && t[i] <= dns.time.back() + 1e-9)
      tw.push_back(t[i]), Ew.push_back(E[i]), ew.push_back(eps[i]), zw.push_back(eps_z[i]);
  const Peak ref = peak_of(dns.time, dns.dissipation), mine = peak_of(t, eps), mine_z = peak_of(t, eps_z);
  json r;
  r["name"] = "tgv_re1600_dns";
  r["source"] = "512^3 pseudo-spectral DNS, van Rees et al. 2011 (HiOCFD case C3.5), tests/reference/tgv_re1600_dns.csv";
  r["peak"] = peak_json(ref);
  r["curve"] = {{"time", dns.time}, {"kinetic_energy", dns.kinetic_energy}, {"dissipation", dns.dissipation}};  // for the report's plot
  r["from"] = tw.empty() ? json(nullptr) : json(tw.front());
  r["to"] = tw.empty() ? json(nullptr) : json(tw.back());
  r["peak_ratio"] = json_number(mine.value / ref.value);
  r["peak_time_shift"] = json_number(mine.time - ref.time);
  r["enstrophy_peak_ratio"] = json_number(mine_z.value / ref.value);
  r["enstrophy_peak_time_shift"] = json_number(mine_z.time - ref.time);
  if (tw.size() >= 2) {
    auto [el2, emax] = relative_errors(tw, ew, dns.time, dns.dissipation);
    auto [zl2, zmax] = relative_errors(tw, zw, dns.time, dns.dissipation);
    auto [kl2, kmax] = relative_errors(tw, Ew, dns.time, dns.kinetic_energy);
    r["dissipation_error_l2"] = el2, r["dissipation_error_max"] = emax;
    r["enstrophy_dissipation_error_l2"] = zl2, r["enstrophy_dissipation_error_max"] = zmax;
    r["kinetic_energy_error_l2"] = kl2, r["kinetic_energy_error_max"] = kmax;
  }
  d["reference"] = r;
  return d;
}

}  // namespace mpapic::compare

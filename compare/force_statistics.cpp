#include "compare/force_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "compare/benchmarks.hpp"
#include "compare/run_inputs.hpp"
#include "compare/spectra.hpp"
#include "data_formats/metrics.hpp"

namespace mpapic::compare {
namespace fs = std::filesystem;
using nlohmann::json;

std::map<std::string, ForceScale> read_forces_head(const fs::path& file) {
  std::map<std::string, ForceScale> out;
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot open");
  std::string line;
  for (int n = 1; std::getline(in, line) && !line.empty() && line[0] == '#'; ++n) {
    // "# cylinder: c_D, c_L = 2 F / (rho U^2 A) with U = 1 (the inflow's mean), L = 0.1, ..."
    const std::size_t colon = line.find(": c_D, c_L = ");
    if (colon == std::string::npos) continue;  // some other comment
    auto number_after = [&](const std::string& key, std::size_t& end) {
      const std::size_t at = line.find(key);
      if (at == std::string::npos)
        throw InputError(file.string() + ":" + std::to_string(n) + ": expected \"" + key + "<number>\" in the head line \"" + line + "\"");
      const char* begin = line.c_str() + at + key.size();
      char* stop = nullptr;
      const double v = std::strtod(begin, &stop);
      if (stop == begin || !(v > 0) || !std::isfinite(v))
        throw InputError(file.string() + ":" + std::to_string(n) + ": expected a positive number after \"" + key + "\" in \"" + line + "\"");
      end = std::size_t(stop - line.c_str());
      return v;
    };
    ForceScale s;
    std::size_t end = 0;
    s.velocity = number_after(" with U = ", end);
    if (line.compare(end, 2, " (") == 0) {
      const std::size_t close = line.find(')', end);
      if (close != std::string::npos) s.source = line.substr(end + 2, close - end - 2);
    }
    s.length = number_after(", L = ", end);
    out[line.substr(2, colon - 2)] = s;
  }
  return out;
}

namespace {
// numpy.kaiser(n, beta): I0(beta sqrt(1 - ((i - a) / a)^2)) / I0(beta), a = (n - 1) / 2.
std::vector<double> kaiser_window(std::size_t n) {
  std::vector<double> w(n, 1.0);
  const double a = (double(n) - 1) / 2, norm = std::cyl_bessel_i(0.0, kaiser_beta);
  for (std::size_t i = 0; n > 1 && i < n; ++i) {
    const double r = (double(i) - a) / a;
    w[i] = std::cyl_bessel_i(0.0, kaiser_beta * std::sqrt(std::max(0.0, 1 - r * r))) / norm;
  }
  return w;
}

// y minus its least-squares line in x.
std::vector<double> detrended(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = y.size();
  double xm = 0, ym = 0;
  for (std::size_t i = 0; i < n; ++i) xm += x[i], ym += y[i];
  xm /= n, ym /= n;
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < n; ++i) sxy += (x[i] - xm) * (y[i] - ym), sxx += (x[i] - xm) * (x[i] - xm);
  const double slope = sxx > 0 ? sxy / sxx : 0;
  std::vector<double> r(n);
  for (std::size_t i = 0; i < n; ++i) r[i] = y[i] - (ym + slope * (x[i] - xm));
  return r;
}

// |DFT_k|^2 of y w, k = 0 .. n/2.
std::vector<double> windowed_power(const std::vector<double>& y, const std::vector<double>& w) {
  std::vector<double> yw(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) yw[i] = y[i] * w[i];
  return dft_power(yw);
}

// numpy.median: the middle value, or the mean of the two middle ones.
double median_of(std::vector<double> v) {
  const std::size_t h = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + h, v.end());
  const double hi = v[h];
  if (v.size() % 2) return hi;
  return 0.5 * (*std::max_element(v.begin(), v.begin() + h) + hi);
}

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / v.size();
}
double std_of(const std::vector<double>& v) {  // population (numpy's default)
  const double m = mean_of(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / v.size());
}

// The PSD bins with a <= f <= b (or f < b when `open_top`).
std::vector<double> bins_in(const Periodogram& p, double a, double b, bool open_top = false) {
  std::vector<double> v;
  for (std::size_t k = 0; k < p.f.size(); ++k)
    if (p.f[k] >= a && (open_top ? p.f[k] < b : p.f[k] <= b)) v.push_back(p.psd[k]);
  return v;
}

// The lag-1 autocorrelation per step of y (index = step) keeping the Fourier bins k >= k_cut
// of the n-point sequence (mean and trend removed, the Kaiser window): the one-sided power
// P_k weighs cos(2 pi k / n). Second: white noise's value in the same band.
std::pair<double, double> lag1_autocorrelation(const std::vector<double>& y, int k_cut) {
  const std::size_t n = y.size();
  std::vector<double> i(n);
  for (std::size_t j = 0; j < n; ++j) i[j] = double(j);
  const std::vector<double> p = windowed_power(detrended(i, y), kaiser_window(n));
  double num = 0, den = 0, wc = 0, ws = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (int(k) < k_cut) continue;
    const double wt = (k == 0 || 2 * k == n) ? 1.0 : 2.0, c = std::cos(2 * std::numbers::pi * double(k) / double(n));
    num += wt * p[k] * c, den += wt * p[k], wc += wt * c, ws += wt;
  }
  return {num / den, wc / ws};
}
}  // namespace

Periodogram kaiser_periodogram(const std::vector<double>& t, const std::vector<double>& y) {
  const std::size_t n = t.size();
  if (n < 4 || y.size() != n || !(t.back() > t.front())) throw std::invalid_argument("kaiser_periodogram: need 4 samples over increasing times");
  std::vector<double> tu(n), yu(n), x(n);
  const double step = (t.back() - t.front()) / double(n - 1);
  std::size_t j = 0;
  for (std::size_t i = 0; i < n; ++i) {
    tu[i] = i + 1 == n ? t.back() : double(i) * step + t.front();  // numpy.linspace
    while (j + 2 < n && t[j + 1] <= tu[i]) ++j;
    yu[i] = tu[i] == t[j + 1] ? y[j + 1] : (y[j + 1] - y[j]) / (t[j + 1] - t[j]) * (tu[i] - t[j]) + y[j];
    x[i] = tu[i] - tu[0];
  }
  const std::vector<double> w = kaiser_window(n);
  const std::vector<double> power = windowed_power(detrended(x, yu), w);
  double w2 = 0;
  for (double v : w) w2 += v * v;
  Periodogram p;
  p.dt = tu[1] - tu[0];
  p.df = 1.0 / (double(n) * p.dt);
  for (std::size_t k = 0; k < power.size(); ++k) {
    const bool edge = k == 0 || 2 * k == n;  // bins without a negative-frequency twin
    p.f.push_back(double(k) * p.df);
    p.psd.push_back((edge ? 1.0 : 2.0) * p.dt * power[k] / w2);
  }
  return p;
}

std::optional<NoiseFloor> noise_floor(const Periodogram& p, double f_lift, double f_max) {
  NoiseFloor s;
  s.f_from = 3.5 * f_lift;
  s.f_to = std::min(f_max, p.f.back());
  const std::vector<double> band = bins_in(p, s.f_from, s.f_to);
  if (band.empty()) return std::nullopt;
  s.bins = int(band.size());
  s.median = median_of(band);
  s.mean = mean_of(band);
  s.variance = s.mean * band.size() * (p.f[1] - p.f[0]);
  s.peak = *std::max_element(p.psd.begin() + 1, p.psd.end());
  s.ratio = s.median / s.peak;
  return s;
}

std::vector<double> moving_average(const std::vector<double>& t, const std::vector<double>& y, double window) {
  std::vector<double> out(y.size());
  std::size_t j0 = 0, j1 = 0;
  double s = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {  // a running sum over the centred window
    while (j1 < t.size() && t[j1] <= t[i] + window / 2) s += y[j1++];
    while (t[j0] < t[i] - window / 2) s -= y[j0++];
    out[i] = s / double(j1 - j0);
  }
  return out;
}

ForceKind force_kind_from_name(const std::string& name) {
  if (name == "shared") return ForceKind::shared;
  if (name == "surface") return ForceKind::surface;
  if (name == "cv") return ForceKind::cv;
  throw std::invalid_argument("force: expected shared, surface or cv, got \"" + name + "\"");
}
const char* force_kind_name(ForceKind k) {
  return k == ForceKind::shared ? "shared" : k == ForceKind::surface ? "surface" : "cv";
}

std::optional<double> ForceStatistics::strouhal() const {
  if (!lift_frequency || !scale) return std::nullopt;
  return *lift_frequency * scale->length / scale->velocity;
}
std::optional<double> ForceStatistics::crossing_strouhal() const {
  if (!crossing_period || !scale) return std::nullopt;
  return scale->length / (scale->velocity * *crossing_period);
}

namespace {
std::string shortest(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}
}  // namespace

ForceStatistics force_statistics(const TimeSeriesTable& table, const fs::path& file, const ForceStatisticsOptions& o) {
  const std::string where = file.string() + ": ";
  if (!(o.from < o.to)) throw InputError(where + "--from (" + shortest(o.from) + ") must be below --to (" + shortest(o.to) + ")");
  if (!(o.window > 0)) throw InputError(where + "--window must be positive, got " + shortest(o.window));
  ForceStatistics s;
  s.obstacle = o.obstacle;
  s.scale = o.scale;
  s.window = o.window;
  if (!table.find(o.obstacle + "_cd")) {
    std::string names;
    for (const std::string& c : table.columns)
      if (c.size() > 3 && c.ends_with("_cd")) names += (names.empty() ? "" : ", ") + c.substr(0, c.size() - 3);
    throw InputError(where + "no column " + o.obstacle + "_cd (obstacles: " + (names.empty() ? "none" : names) + ")");
  }
  std::string suffix = o.force == ForceKind::cv ? "_cv" : o.force == ForceKind::surface ? "_surface" : "";
  if (!suffix.empty() && !table.find(o.obstacle + "_cd" + suffix)) {
    if (o.force == ForceKind::cv)
      throw InputError(where + "no column " + o.obstacle + "_cd_cv (the control-volume force: APIC runs write it)");
    suffix = "";  // a run from before the APIC solver wrote both: <o>_cd is the surface force
  }
  s.cd_column = o.obstacle + "_cd" + suffix, s.cl_column = o.obstacle + "_cl" + suffix;
  const std::vector<double>* cd = table.find(s.cd_column);
  const std::vector<double>* cl = table.find(s.cl_column);
  if (!cl) throw InputError(where + "no column " + s.cl_column + " beside " + s.cd_column);
  // The filter runs over the whole file, so samples near `from` average over their neighbours before it.
  const std::vector<double> cd_f = moving_average(table.time, *cd, o.window), cl_f = moving_average(table.time, *cl, o.window);
  for (std::size_t i = 0; i < table.time.size(); ++i)
    if (table.time[i] >= o.from && table.time[i] <= o.to) {
      s.time.push_back(table.time[i]);
      s.cd.push_back((*cd)[i]), s.cl.push_back((*cl)[i]), s.cd_filtered.push_back(cd_f[i]), s.cl_filtered.push_back(cl_f[i]);
    }
  s.samples = s.time.size();
  if (s.samples < 4 || !(s.time.back() > s.time.front()))
    throw InputError(where + "column time: " + std::to_string(s.samples) + " samples in t = " + shortest(o.from) + ".." +
                     shortest(o.to) + "; at least 4 at distinct times are needed");
  s.from = s.time.front(), s.to = s.time.back();

  s.cd_mean = mean_of(s.cd), s.cd_std = std_of(s.cd), s.cd_max = *std::max_element(s.cd.begin(), s.cd.end());
  s.cl_max = *std::max_element(s.cl.begin(), s.cl.end()), s.cl_min = *std::min_element(s.cl.begin(), s.cl.end());
  s.cl_amplitude = 0.5 * (s.cl_max - s.cl_min);
  s.cd_filtered_max = *std::max_element(s.cd_filtered.begin(), s.cd_filtered.end());
  s.cd_filtered_std = std_of(s.cd_filtered);
  s.cl_filtered_max = *std::max_element(s.cl_filtered.begin(), s.cl_filtered.end());
  s.cl_filtered_min = *std::min_element(s.cl_filtered.begin(), s.cl_filtered.end());
  s.cl_filtered_amplitude = 0.5 * (s.cl_filtered_max - s.cl_filtered_min);

  if (s.samples >= 8 && s.cl_max > s.cl_min) {  // the frequency compare gates: the Hann PSD's peak
    s.lift_spectrum = temporal_spectrum(s.time, s.cl);
    const PeakTest pk = dominant_peak(*s.lift_spectrum, s.to - s.from);
    s.peak_contrast = pk.contrast;
    if (pk.clear) s.lift_frequency = pk.frequency;
    else s.lift_frequency_note = pk.why_not;
  } else {
    s.lift_frequency_note = s.samples < 8 ? "fewer than 8 samples" : "the signal is constant";
  }

  // The period the docs quote: upward zero crossings of the filtered lift minus its mean.
  const double m = mean_of(s.cl_filtered);
  std::vector<double> up;
  for (std::size_t i = 0; i + 1 < s.samples; ++i) {
    const double a = s.cl_filtered[i] - m, b = s.cl_filtered[i + 1] - m;
    if (a < 0 && 0 <= b) up.push_back(s.time[i] + (s.time[i + 1] - s.time[i]) * (-a) / (b - a));
  }
  s.crossing_periods = std::max(int(up.size()) - 1, 0);
  if (up.size() >= 2) s.crossing_period = (up.back() - up.front()) / double(up.size() - 1);

  s.lift_psd = kaiser_periodogram(s.time, s.cl);
  if (s.crossing_period) {
    const double f_lift = 1.0 / *s.crossing_period;
    s.floor = noise_floor(s.lift_psd, f_lift, o.psd_fmax);
    if (s.floor)
      for (double a = s.floor->f_from; a < s.floor->f_to;) {  // octaves from 3.5 f_L
        const double b = std::min(2 * a, s.floor->f_to);
        const std::vector<double> v = bins_in(s.lift_psd, a, b, b < s.floor->f_to);
        if (!v.empty()) s.octaves.push_back({a, b, median_of(v)});
        a = b;
      }
    const double span = s.to - s.from;
    const double n = double(s.samples);
    const int k_cut = int(std::ceil((3.5 * f_lift + 5.0 / span) * span * n / (n - 1)));  // 5 bins clear the Kaiser lobe
    auto [r1, white] = lag1_autocorrelation(s.cl, k_cut);
    s.lag1 = r1, s.lag1_white = white, s.lag1_cut = k_cut / span * (n - 1) / n;
  }
  const std::vector<double> top = bins_in(s.lift_psd, s.lift_psd.f.back() / 2, s.lift_psd.f.back());
  s.top_half_bins = int(top.size());
  if (!top.empty()) s.top_half_median = median_of(top);
  return s;
}

json force_statistics_json(const ForceStatistics& s, bool series) {
  auto opt = [](const std::optional<double>& v) { return v ? json_number(*v) : json(nullptr); };
  const json none = nullptr;
  json b = {{"obstacle", s.obstacle}, {"cd_column", s.cd_column}, {"cl_column", s.cl_column},
            {"from", s.from}, {"to", s.to}, {"samples", s.samples},
            {"reference_velocity", s.scale ? json(s.scale->velocity) : none},
            {"reference_length", s.scale ? json(s.scale->length) : none},
            {"reference_source", s.scale ? json(s.scale->source) : none},
            {"cd_mean", s.cd_mean}, {"cd_max", s.cd_max}, {"cd_std", s.cd_std},
            {"cl_max", s.cl_max}, {"cl_min", s.cl_min}, {"cl_amplitude", s.cl_amplitude},
            {"lift_frequency", opt(s.lift_frequency)}, {"strouhal", opt(s.strouhal())},
            {"filter_window", s.window}, {"cd_max_filtered", s.cd_filtered_max}, {"cd_std_filtered", s.cd_filtered_std},
            {"cl_max_filtered", s.cl_filtered_max}, {"cl_min_filtered", s.cl_filtered_min},
            {"cl_amplitude_filtered", s.cl_filtered_amplitude},
            {"crossing_periods", s.crossing_periods},
            {"crossing_frequency", s.crossing_period ? json_number(1.0 / *s.crossing_period) : none},
            {"crossing_strouhal", opt(s.crossing_strouhal())}};
  if (s.lift_spectrum) b["peak_contrast"] = opt(s.peak_contrast);
  if (!s.lift_frequency) b["strouhal_note"] = s.lift_frequency_note;
  json psd = {{"samples", s.samples}, {"dt", s.lift_psd.dt}, {"df", s.lift_psd.df}, {"nyquist", s.lift_psd.f.back()},
              {"kaiser_beta", kaiser_beta}, {"top_half_median", opt(s.top_half_median)}, {"top_half_bins", s.top_half_bins}};
  psd["floor"] = nullptr;
  if (s.floor)
    psd["floor"] = {{"f_from", s.floor->f_from}, {"f_to", s.floor->f_to}, {"bins", s.floor->bins}, {"median", s.floor->median},
                    {"mean", s.floor->mean}, {"variance", s.floor->variance}, {"peak", s.floor->peak}, {"ratio", json_number(s.floor->ratio)}};
  psd["octaves"] = json::array();
  for (const auto& o : s.octaves) psd["octaves"].push_back({{"f_from", o.f_from}, {"f_to", o.f_to}, {"median", o.median}});
  b["lift_psd"] = psd;
  b["lag1_autocorrelation"] = s.lag1 ? json{{"value", json_number(*s.lag1)}, {"white", json_number(*s.lag1_white)}, {"f_cut", *s.lag1_cut}}
                                     : json(nullptr);
  if (series)
    b["series"] = {{"time", s.time}, {"cd", s.cd}, {"cl", s.cl}, {"cd_filtered", s.cd_filtered}, {"cl_filtered", s.cl_filtered},
                   {"psd_frequency", s.lift_psd.f}, {"psd", s.lift_psd.psd}};
  return b;
}

std::string force_statistics_text(const ForceStatistics& s) {
  std::ostringstream o;
  char buf[400];
  auto line = [&](const char* fmt, auto... v) {
    std::snprintf(buf, sizeof buf, fmt, v...);
    o << buf << "\n";
  };
  line("%s: columns %s, %s; samples %zu, t in [%.3f, %.3f], %d lift periods", s.obstacle.c_str(), s.cd_column.c_str(),
       s.cl_column.c_str(), s.samples, s.from, s.to, s.crossing_periods);
  if (s.scale)
    line("scale         U = %.6g (%s), L = %.6g", s.scale->velocity, s.scale->source.c_str(), s.scale->length);
  else
    o << "scale         none (the file states no U, L and none was given): no St\n";
  auto num = [](const std::optional<double>& v, const char* fmt) {
    char b[64];
    if (!v) return std::string("-");
    std::snprintf(b, sizeof b, fmt, *v);
    return std::string(b);
  };
  line("St            %s   (zero crossings of the filtered c_L; Hann PSD peak: %s, f %s%s%s)",
       num(s.crossing_strouhal(), "%.4f").c_str(), num(s.strouhal(), "%.4f").c_str(), num(s.lift_frequency, "%.4g").c_str(),
       s.lift_frequency ? "" : ": ", s.lift_frequency_note.c_str());
  line("c_D max       raw %.4f   filtered %.4f", s.cd_max, s.cd_filtered_max);
  line("c_D mean      %.4f   (raw std %.4f, filtered std %.4f)", s.cd_mean, s.cd_std, s.cd_filtered_std);
  line("c_L max       raw %.4f   filtered %.4f", s.cl_max, s.cl_filtered_max);
  line("c_L min       raw %.4f   filtered %.4f", s.cl_min, s.cl_filtered_min);
  line("c_L amplitude raw %.4f   filtered %.4f   (filter: centred moving average over %.4g)", s.cl_amplitude,
       s.cl_filtered_amplitude, s.window);
  const Periodogram& p = s.lift_psd;
  line("c_L PSD       %zu samples, uniform dt %.4g, df %.4g, Nyquist %.4g, Kaiser beta %g periodogram", s.samples,
       (s.to - s.from) / double(s.samples - 1), p.df, p.f.back(), kaiser_beta);
  if (s.floor) {
    const NoiseFloor& f = *s.floor;
    line("c_L PSD >3.5fL f %.4g..%.4g, %d bins: median %.3e   mean %.3e   variance %.3e", f.f_from, f.f_to, f.bins, f.median,
         f.mean, f.variance);
    line("c_L PSD floor / peak %.3e   (peak %.3e)", f.ratio, f.peak);
    const double f_lift = f.f_from / 3.5;
    for (const auto& b : s.octaves)
      line("c_L PSD band  f %8.4g..%-8.4g (%5.3g..%-5.3g f_L): median %.3e", b.f_from, b.f_to, b.f_from / f_lift, b.f_to / f_lift,
           b.median);
  } else {
    o << "c_L PSD above 3.5 f_L: " << (s.crossing_period ? "no bins below --psd-fmax" : "no f_L (fewer than 2 upward zero crossings)") << "\n";
  }
  if (s.top_half_median)
    line("c_L PSD top half f %.4g..%.4g (to Nyquist), %d bins: median %.3e", p.f.back() / 2, p.f.back(), s.top_half_bins,
         *s.top_half_median);
  if (s.lag1)
    line("c_L lag-1 autocorrelation (per step, above %.4g): %.3f   (white noise in that band: %.3f)", *s.lag1_cut, *s.lag1,
         *s.lag1_white);
  return o.str();
}

}  // namespace mpapic::compare

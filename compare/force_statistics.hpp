#pragma once
// The statistics of one obstacle's c_D and c_L in a forces.csv over from <= t <= to: raw and
// after a centred moving average, the lift frequency two ways (the peak of the Hann PSD, what
// compare gates; the mean period between upward zero crossings of the filtered lift, what
// the docs quote), and the lift's noise floor above the third harmonic. The one owner of
// these numbers: `mpapic forces`, compare's BENCH (benchmarks.cpp) and scripts/force_summary.py
// read them from here. Definitions and why: compare/benchmarks.md.

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "compare/spectra.hpp"
#include "data_formats/time_series_csv.hpp"

namespace mpapic::compare {

// The scale a forces.csv states for an obstacle's coefficients in its '#' head line
// (data_formats/force_coefficients.cpp forces_csv_head): U, where U came from, and L.
struct ForceScale {
  double velocity = 0, length = 0;
  std::string source;  // "the inflow's mean", "obstacle.reference.velocity", ... or where it was given
};
// Per obstacle name; empty for a file written before the head existed. Throws InputError
// naming the file and line on a head line without "U = <number>" and "L = <number>".
std::map<std::string, ForceScale> read_forces_head(const std::filesystem::path& file);

// The lift's one-sided PSD for the noise floor: y(t) interpolated linearly onto n = len(t)
// uniform times, mean and linear trend removed, a Kaiser window (beta 14: side lobes below
// 1e-13 of the peak, so the shedding line's leakage stays under OpenFOAM's floor), one
// periodogram, normalised so sum PSD df = the window-weighted variance.
inline constexpr double kaiser_beta = 14;
struct Periodogram {
  double dt = 0, df = 0;
  std::vector<double> f, psd;  // f[k] = k df, k = 0 .. n/2
};
Periodogram kaiser_periodogram(const std::vector<double>& t, const std::vector<double>& y);

// The PSD above the third harmonic: 3.5 f_L <= f <= min(f_max, Nyquist).
struct NoiseFloor {
  double f_from = 0, f_to = 0;
  int bins = 0;
  double median = 0, mean = 0, variance = 0;  // variance: sum PSD df over the band
  double peak = 0;   // the highest bin above f = 0 (the shedding line)
  double ratio = 0;  // median / peak
};
std::optional<NoiseFloor> noise_floor(const Periodogram& p, double f_lift, double f_max);
// The floor's band top when none is given (time units; channel_2d: f_L ~ 3, so 3.5 f_L..34 f_L).
inline constexpr double default_psd_fmax = 100;

// The centred moving average over [t_i - w/2, t_i + w/2] on uneven steps. It shrinks a
// sinusoid of period T by sinc(w / T).
std::vector<double> moving_average(const std::vector<double>& t, const std::vector<double>& y, double window);

// Which columns: shared <o>_cd, <o>_cl (what both solvers write; for APIC the measurement
// apic.force selects), or the APIC solver's surface (<o>_cd_surface; <o>_cd in files that
// lack it) or control-volume force (<o>_cd_cv).
enum class ForceKind { shared, surface, cv };
ForceKind force_kind_from_name(const std::string& name);  // throws std::invalid_argument
const char* force_kind_name(ForceKind k);

struct ForceStatisticsOptions {
  std::string obstacle;
  ForceKind force = ForceKind::shared;
  double from = -1e300, to = 1e300;
  double window = 0.02;  // the moving average, time units: short against the shedding period
  double psd_fmax = default_psd_fmax;
  std::optional<ForceScale> scale;  // for St; none: St is null
};

struct ForceStatistics {
  std::string obstacle, cd_column, cl_column;
  std::optional<ForceScale> scale;
  std::size_t samples = 0;
  double from = 0, to = 0;
  double cd_mean = 0, cd_max = 0, cd_std = 0, cl_max = 0, cl_min = 0, cl_amplitude = 0;
  double window = 0;
  double cd_filtered_max = 0, cd_filtered_std = 0, cl_filtered_max = 0, cl_filtered_min = 0, cl_filtered_amplitude = 0;
  // The Hann PSD's peak (compare/spectra.hpp temporal_spectrum, benchmarks.hpp dominant_peak).
  std::optional<Spectrum> lift_spectrum;  // absent below 8 samples or for a constant c_L
  std::optional<double> lift_frequency, peak_contrast;
  std::string lift_frequency_note;  // why lift_frequency is absent
  // Upward zero crossings of the filtered lift minus its mean; period and f_L need 2.
  int crossing_periods = 0;
  std::optional<double> crossing_period;
  Periodogram lift_psd;  // of the raw c_L
  std::optional<NoiseFloor> floor;  // over 3.5 / crossing_period .. psd_fmax
  struct Band {
    double f_from, f_to, median;
  };
  std::vector<Band> octaves;  // the floor's band in octaves from 3.5 f_L
  std::optional<double> top_half_median;  // the PSD over Nyquist/2..Nyquist
  int top_half_bins = 0;
  // The lag-1 autocorrelation per step of the raw c_L high-passed above f_cut = 3.5 f_L + 5 df
  // (compare/benchmarks.md), and white noise's value in the same band.
  std::optional<double> lag1, lag1_white, lag1_cut;
  std::vector<double> time, cd, cl, cd_filtered, cl_filtered;  // over the window
  std::optional<double> strouhal() const;           // lift_frequency L / U
  std::optional<double> crossing_strouhal() const;  // L / (U crossing_period)
};

// Throws InputError naming the file and the column (no such obstacle or column: the
// obstacles it has), fewer than 4 samples in [from, to], from >= to.
ForceStatistics force_statistics(const TimeSeriesTable& table, const std::filesystem::path& file,
                                 const ForceStatisticsOptions& o);

// The shape of `mpapic forces --json` (compare/benchmarks.md); `series` adds the curves
// and the lift PSD (for scripts/force_summary.py --plot).
nlohmann::json force_statistics_json(const ForceStatistics& s, bool series);
// The text summary of `mpapic forces`, one quantity a line.
std::string force_statistics_text(const ForceStatistics& s);

}  // namespace mpapic::compare

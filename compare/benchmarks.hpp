#pragma once
// Benchmark quantities of a run from its forces.csv (c_D mean and max, c_L max, min and
// amplitude, lift frequency, Strouhal number) and the peak frequencies of its probe
// signals (probes.csv), over t >= from. JSON shapes: BENCH and "probes" in
// data_formats/metrics.md. Temporal spectra are appended to `rows`.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "compare/spectra.hpp"

#include "data_formats/case_file.hpp"
#include "data_formats/metrics.hpp"

namespace mpapic::compare {

// Whether a temporal PSD has a frequency worth calling "the" frequency (St): the window
// must hold at least min_periods periods of the highest bin, and that bin must stand
// min_contrast times above the median bin. Measured: channel_2d_ci's shedding peak stands
// 5e4 (APIC) to 1e9 (OpenFOAM) above it; vortex_sheet_2d_ci's disc c_L, broadband, 4..5.
inline constexpr double min_periods = 3, min_contrast = 20;
struct PeakTest {
  double frequency = 0;  // the highest bin, refined (peak_frequency)
  std::optional<double> contrast;
  double periods = 0;
  bool clear = false;
  std::string why_not;   // empty when clear
};
PeakTest dominant_peak(const Spectrum& psd, double duration);

// null without forces.csv or without an obstacle's _cd/_cl columns. Throws InputError
// (compare_runs.hpp) on an unreadable file.
nlohmann::json benchmark_of(const std::filesystem::path& run_dir, const Case& c, double from, const std::string& label,
                            std::vector<SpectrumRow>& rows);
// {} without probes.csv; one entry per non-constant column.
nlohmann::json probes_of(const std::filesystem::path& run_dir, const Case& c, double from, const std::string& label,
                         std::vector<SpectrumRow>& rows);

// ---- The decay of the 3D Taylor-Green vortex (initial.type = "taylor_green_vortex") ----
// compare/benchmarks.md: E(t) = 1/2 <|u|^2>, the dissipation eps = -dE/dt and 2 nu <Z>
// (Z = 1/2 <|omega|^2>, equal to eps for a resolved incompressible periodic flow), their
// peaks and their errors against the 512^3 spectral DNS at Re = 1600.

// A decay curve per unit volume: time, kinetic energy, -dE/dt, enstrophy 1/2 <|omega|^2>.
struct DecayCurve {
  std::vector<double> time, kinetic_energy, dissipation, enstrophy;
};
// Parses the CSV of tests/reference/tgv_re1600_dns.csv ('#' comments, the header
// time,kinetic_energy,dissipation,enstrophy, then rows). Throws std::runtime_error naming
// `name` and the line on anything else.
DecayCurve parse_decay_csv(const std::string& text, const std::string& name);
// The DNS of van Rees et al. 2011 (HiOCFD case C3.5), compiled in from that file.
const DecayCurve& taylor_green_re1600_dns();

// df/dt at every sample, second order on non-uniform times (three-point Lagrange; one-sided
// at the ends). Fewer than 2 samples: empty; 2: the difference quotient at both.
std::vector<double> time_derivative(const std::vector<double>& t, const std::vector<double>& f);
// The largest sample, moved to the vertex of the parabola through it and its neighbours
// when that is a maximum inside them (an interior peak between samples).
struct Peak {
  double time = 0, value = 0;
};
Peak peak_of(const std::vector<double>& t, const std::vector<double>& f);
// Linear interpolation of (t, f) at x (clamped to the ends).
double interpolate(const std::vector<double>& t, const std::vector<double>& f, double x);

// JSON shape "dissipation" in data_formats/metrics.md; null unless the case starts from the
// 3D Taylor-Green vortex. t, E and Z are one run's whole-domain frame series (NaN frames are
// skipped). "reference" (the DNS peak, and the errors of this run against it) is filled when
// the case is the DNS's: Re = velocity / nu = 1600 on the [0, 2 pi]^3 cube; else a note says why not.
nlohmann::json dissipation_of(const std::vector<double>& t, const std::vector<double>& E, const std::vector<double>& Z,
                              const Case& c);

}  // namespace mpapic::compare

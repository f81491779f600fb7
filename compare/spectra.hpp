#pragma once
// Energy spectra with FFTW (definitions and normalisation in compare/spectra.md).
// A SpectralAnalyzer makes its FFTW plans once for one grid shape and reuses them for
// every frame; plan creation is serialised by a global mutex (the FFTW planner is not
// thread-safe), execution uses the analyzer's own buffers, so one analyzer per thread.

#include <array>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "compare/sampled_field.hpp"

namespace mpapic::compare {

struct Spectrum {
  double dk = 0.0;
  std::vector<double> k;  // shell / mode centres (rad per length, or frequency for temporal)
  std::vector<double> E;  // energy per unit k: sum_n E[n] * dk = the energy
  double total() const;                 // sum E dk
  double above(double k_cut) const;     // sum over k >= k_cut of E dk
};

class SpectralAnalyzer {
 public:
  // `taper[a]`: Hann-window axis a (non-periodic axes of the grid, or every axis of a crop).
  // `mask_taper`: width in cells of the smooth ramp that weights points near masked ones
  // (mask_edge_taper below); 0: masked points are cut out sharply.
  SpectralAnalyzer(const SampleGrid& grid, std::array<bool, 3> taper, unsigned fftw_flags = 0 /*FFTW_ESTIMATE*/,
                   double mask_taper = 0.0);
  ~SpectralAnalyzer();
  SpectralAnalyzer(const SpectralAnalyzer&) = delete;
  SpectralAnalyzer& operator=(const SpectralAnalyzer&) = delete;

  // Shell-summed E(k) of a vector field (3 per point; the `components` given, by default
  // the first `dim`: the velocity), masked points contribute nothing; normalised so that
  //   sum_n E(k_n) dk = 1/2 sum_valid W |v|^2 / sum_valid W,   W = (m prod_a w_a)^2
  // with m the mask-edge ramp (1 everywhere when mask_taper = 0)
  // (= 1/2 <|v|^2> over the valid points when nothing is tapered), dk = 2 pi / max L.
  Spectrum shell(const std::vector<double>& field, const std::vector<std::uint8_t>& valid,
                 const std::vector<int>& components = {});
  // 1D spectrum E(k_axis) along a periodic axis averaged over all lines of the others:
  //   sum_m E(k_m) dk_axis = 1/2 <|v|^2> over valid points, dk_axis = 2 pi / L_axis.
  Spectrum line(const std::vector<double>& velocity, const std::vector<std::uint8_t>& valid, int axis);

  const SampleGrid& grid() const { return grid_; }

 private:
  struct Plans;
  SampleGrid grid_;
  std::array<bool, 3> taper_;
  std::array<std::vector<double>, 3> window_;  // per-axis Hann weights (1 where untapered)
  double mask_taper_;
  // Mask-edge ramps of the last masks seen (every frame of a compare reuses a few masks).
  std::vector<std::pair<std::vector<std::uint8_t>, std::vector<double>>> ramp_cache_;
  const std::vector<double>& mask_ramp(const std::vector<std::uint8_t>& valid);
  std::unique_ptr<Plans> plans_;
  unsigned flags_;
};

// The components of the microrotation field: w_z in 2D (w is a scalar there), all three in 3D.
std::vector<int> microrotation_components(int dim);

// Hann weight of sample i of n (symmetric, never 0 at the ends: sin^2(pi (i + 1/2) / n)).
double hann(int i, int n);

// Per-point weight that rises smoothly from 0 at masked points to 1 at `width` cells from
// the nearest one: sin^2(pi d / (2 width)) for d < width, with d the Euclidean distance in
// cells between point centres (across periodic axes; the box edges are not masks). It keeps
// the indicator's step at an obstacle's or a wall band's edge out of the high-k shells.
std::vector<double> mask_edge_taper(const SampleGrid& grid, const std::vector<std::uint8_t>& valid, double width);

// A sub-grid [x0, x1] x [y0, y1] (x [z0, z1]) of `grid` (points whose centres lie inside)
// and the copy of velocity / valid on it.
struct GridWindow {
  SampleGrid grid;
  std::array<int, 3> first{0, 0, 0};
};
GridWindow grid_window(const SampleGrid& grid, const std::vector<double>& box);
void crop(const SampleGrid& grid, const GridWindow& w, const std::vector<double>& velocity,
          const std::vector<std::uint8_t>& valid, std::vector<double>& v_out, std::vector<std::uint8_t>& valid_out);

// Temporal spectrum of a sampled signal (times need not be uniform: the signal is
// interpolated linearly onto as many uniform samples), mean removed, Hann window,
// one-sided PSD with sum PSD df = the window-weighted variance. k holds frequencies.
Spectrum temporal_spectrum(const std::vector<double>& time, const std::vector<double>& signal);
// |X_m|^2, m = 0 .. n/2, of the real DFT X_m = sum_j x_j exp(-2 pi i j m / n) (unnormalised).
std::vector<double> dft_power(const std::vector<double>& x);
// Frequency of the highest PSD bin above f = 0, refined by a parabola through it and its
// neighbours (log PSD). 0 when the signal is constant.
double peak_frequency(const Spectrum& psd);

// Least-squares slope of log E against log k over k in [k_lo, k_hi] (E > 0 only).
double spectral_slope(const Spectrum& s, double k_lo, double k_hi);

}  // namespace mpapic::compare

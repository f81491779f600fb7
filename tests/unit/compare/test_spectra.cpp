// Spectra: Parseval (the normalisation of E(k)), shell binning, spectral slope, Hann
// windowing and temporal spectra, each against a field with a known answer.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>

#include <fftw3.h>

#include "compare/spectra.hpp"

using namespace mpapic::compare;
constexpr double pi = std::numbers::pi;

namespace {
SampleGrid make_grid(int dim, std::array<int, 3> n, double h, std::array<bool, 3> periodic) {
  SampleGrid g;
  g.dim = dim;
  g.n = n;
  g.h = h;
  g.origin = {0.5 * h, 0.5 * h, dim == 3 ? 0.5 * h : 0.0};
  g.periodic = periodic;
  return g;
}
double mean_energy(const SampleGrid& g, const std::vector<double>& v, const std::vector<std::uint8_t>& valid) {
  double s = 0;
  std::size_t n = 0;
  for (std::size_t p = 0; p < g.size(); ++p)
    if (valid[p]) {
      ++n;
      for (int c = 0; c < g.dim; ++c) s += v[3 * p + c] * v[3 * p + c];
    }
  return 0.5 * s / n;
}
}  // namespace

// Physics: sum_k E(k) dk must equal the kinetic energy per unit mass (Parseval), over the
// valid points only (masked points excluded), in 2D and 3D, for shell and 1D spectra.
TEST(Spectra, ParsevalShellAndLineSpectra2DAnd3D) {
  std::mt19937 rng(7);
  std::normal_distribution<double> nd;
  for (int dim : {2, 3}) {
    SampleGrid g = dim == 2 ? make_grid(2, {32, 24, 1}, 0.1, {true, true, false}) : make_grid(3, {12, 10, 8}, 0.2, {true, true, true});
    std::vector<double> v(3 * g.size());
    std::vector<std::uint8_t> valid(g.size(), 1);
    for (auto& x : v) x = nd(rng);
    for (std::size_t p = 0; p < g.size(); p += 7) valid[p] = 0;  // masked points: excluded
    for (std::size_t p = 0; p < g.size(); p += 7) v[3 * p] = 1e6;  // and their values never enter
    if (dim == 2)
      for (std::size_t p = 0; p < g.size(); ++p) v[3 * p + 2] = 0;
    double ke = mean_energy(g, v, valid);
    SpectralAnalyzer an(g, {false, false, false});
    Spectrum s = an.shell(v, valid);
    EXPECT_NEAR(s.total(), ke, 1e-12 * ke) << "dim " << dim;
    EXPECT_NEAR(s.dk, 2 * pi / (g.n[0] * g.h), 1e-15);
    for (int a = 0; a < dim; ++a) {
      Spectrum l = an.line(v, valid, a);
      EXPECT_NEAR(l.total(), ke, 1e-12 * ke) << "dim " << dim << " axis " << a;
    }
  }
}

// Physics: the ABC flow (A = B = C = 1) on [0, 2 pi]^3 has kinetic energy 1/2 <|v|^2> = 3/2,
// all of it at |k| = 1: the shell spectrum holds 3/2 in shell 1 and nothing elsewhere
// (Parseval with a known total, not only the sum of the same samples). The same field as a
// microrotation in 2D uses w_z alone: a field with only w_x, w_y has no 2D microrotation
// spectrum.
TEST(Spectra, AbcFlowEnergyInShellOneAndMicrorotationComponents) {
  const int n = 16;
  const double h = 2 * pi / n;
  SampleGrid g = make_grid(3, {n, n, n}, h, {true, true, true});
  std::vector<double> v(3 * g.size());
  std::vector<std::uint8_t> valid(g.size(), 1);
  for (std::size_t p = 0; p < g.size(); ++p) {
    auto x = g.point(p);
    v[3 * p] = std::sin(x[2]) + std::cos(x[1]);
    v[3 * p + 1] = std::sin(x[0]) + std::cos(x[2]);
    v[3 * p + 2] = std::sin(x[1]) + std::cos(x[0]);
  }
  SpectralAnalyzer an(g, {false, false, false});
  Spectrum s = an.shell(v, valid);
  EXPECT_NEAR(s.total(), 1.5, 1e-12);
  ASSERT_GT(s.E.size(), 1u);
  EXPECT_NEAR(s.E[1] * s.dk, 1.5, 1e-12);
  EXPECT_NEAR(s.dk, 1.0, 1e-14);
  // Only the z component: 1/2 <w_z^2> = 1/2.
  EXPECT_NEAR(an.shell(v, valid, {2}).total(), 0.5, 1e-12);
  EXPECT_EQ(microrotation_components(2), std::vector<int>{2});
  EXPECT_EQ(microrotation_components(3), (std::vector<int>{0, 1, 2}));
  SampleGrid g2 = make_grid(2, {n, n, 1}, h, {true, true, false});
  std::vector<double> w(3 * g2.size(), 0.0);
  std::vector<std::uint8_t> valid2(g2.size(), 1);
  for (std::size_t p = 0; p < g2.size(); ++p) w[3 * p] = 1.0, w[3 * p + 1] = -2.0, w[3 * p + 2] = std::sin(g2.point(p)[0]);
  SpectralAnalyzer an2(g2, {false, false, false});
  EXPECT_NEAR(an2.shell(w, valid2, microrotation_components(2)).total(), 0.25, 1e-12);  // 1/2 <sin^2 x>
}

// Physics: with a Hann taper the spectrum integrates to the window-weighted energy
// (the energy correction), exactly.
TEST(Spectra, TaperedSpectrumIntegratesToWeightedEnergy) {
  SampleGrid g = make_grid(2, {40, 30, 1}, 0.05, {false, false, false});
  std::mt19937 rng(3);
  std::normal_distribution<double> nd;
  std::vector<double> v(3 * g.size(), 0.0);
  std::vector<std::uint8_t> valid(g.size(), 1);
  for (std::size_t p = 0; p < g.size(); ++p) v[3 * p] = nd(rng), v[3 * p + 1] = nd(rng);
  double num = 0, den = 0;
  for (int j = 0; j < 30; ++j)
    for (int i = 0; i < 40; ++i) {
      double W = std::pow(hann(i, 40) * hann(j, 30), 2);
      std::size_t p = g.index(i, j, 0);
      num += 0.5 * W * (v[3 * p] * v[3 * p] + v[3 * p + 1] * v[3 * p + 1]);
      den += W;
    }
  SpectralAnalyzer an(g, {true, true, false});
  EXPECT_NEAR(an.shell(v, valid).total(), num / den, 1e-12 * num / den);
}

// Physics: the same energy correction in 3D with the taper on the non-periodic axis only
// (a channel: walls in y, periodic x and z), the three components, a masked block (a
// solid) left out of both sums: one code path for 2D and 3D.
TEST(Spectra, TaperedSpectrumIntegratesToWeightedEnergy3D) {
  SampleGrid g = make_grid(3, {16, 12, 10}, 0.1, {true, false, true});
  std::mt19937 rng(5);
  std::normal_distribution<double> nd;
  std::vector<double> v(3 * g.size());
  std::vector<std::uint8_t> valid(g.size(), 1);
  for (auto& x : v) x = nd(rng);
  for (int k = 3; k < 6; ++k)
    for (int j = 4; j < 7; ++j)
      for (int i = 5; i < 9; ++i) valid[g.index(i, j, k)] = 0;
  double num = 0, den = 0;
  for (int k = 0; k < 10; ++k)
    for (int j = 0; j < 12; ++j)
      for (int i = 0; i < 16; ++i) {
        std::size_t p = g.index(i, j, k);
        if (!valid[p]) continue;
        double W = std::pow(hann(j, 12), 2);
        num += 0.5 * W * (v[3 * p] * v[3 * p] + v[3 * p + 1] * v[3 * p + 1] + v[3 * p + 2] * v[3 * p + 2]);
        den += W;
      }
  SpectralAnalyzer an(g, {false, true, false});
  EXPECT_NEAR(an.shell(v, valid).total(), num / den, 1e-12 * num / den);
}

// Physics: a single Fourier mode with |k| = 5 (2 pi / L) puts all its energy into shell 5.
TEST(Spectra, SingleModeFillsOneShell) {
  SampleGrid g = make_grid(2, {64, 64, 1}, 1.0 / 64, {true, true, false});
  std::vector<double> v(3 * g.size(), 0.0);
  std::vector<std::uint8_t> valid(g.size(), 1);
  for (std::size_t p = 0; p < g.size(); ++p) {
    auto x = g.point(p);
    // divergence-free: psi = cos(2 pi (3x + 4y)); u = psi_y, v = -psi_x
    double ph = 2 * pi * (3 * x[0] + 4 * x[1]);
    v[3 * p] = -8 * pi * std::sin(ph);
    v[3 * p + 1] = 6 * pi * std::sin(ph);
  }
  SpectralAnalyzer an(g, {false, false, false});
  Spectrum s = an.shell(v, valid);
  double total = s.total();
  ASSERT_GT(s.E.size(), 5u);
  EXPECT_NEAR(s.E[5] * s.dk, total, 1e-12 * total);
  EXPECT_NEAR(s.k[5], 5 * 2 * pi, 1e-12);
}

// Physics: a divergence-free field built with E(k) ~ k^-3 (streamfunction amplitude
// k^-3, random phases) gives a fitted slope of -3.
TEST(Spectra, PowerLawFieldHasSlopeMinusThree) {
  const int n = 256;
  SampleGrid g = make_grid(2, {n, n, 1}, 2 * pi / n, {true, true, false});
  int hx = n / 2 + 1;
  fftw_complex* ux = fftw_alloc_complex(n * hx);
  fftw_complex* uy = fftw_alloc_complex(n * hx);
  double* rx = fftw_alloc_real(n * n);
  double* ry = fftw_alloc_real(n * n);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ph(0, 2 * pi);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < hx; ++i) {
      double kx = i, ky = j <= n / 2 ? j : j - n, k = std::hypot(kx, ky);
      double amp = (k >= 1 && k < n / 3) ? std::pow(k, -3.0) : 0.0;
      double a = ph(rng);
      std::complex<double> psi = std::polar(amp, a);
      std::complex<double> I(0, 1);
      std::complex<double> u = I * ky * psi, w = -I * kx * psi;
      ux[j * hx + i][0] = u.real(), ux[j * hx + i][1] = u.imag();
      uy[j * hx + i][0] = w.real(), uy[j * hx + i][1] = w.imag();
    }
  fftw_plan px = fftw_plan_dft_c2r_2d(n, n, ux, rx, FFTW_ESTIMATE);
  fftw_plan py = fftw_plan_dft_c2r_2d(n, n, uy, ry, FFTW_ESTIMATE);
  fftw_execute(px);
  fftw_execute(py);
  std::vector<double> v(3 * g.size(), 0.0);
  std::vector<std::uint8_t> valid(g.size(), 1);
  for (std::size_t p = 0; p < g.size(); ++p) v[3 * p] = rx[p], v[3 * p + 1] = ry[p];
  fftw_destroy_plan(px);
  fftw_destroy_plan(py);
  fftw_free(ux), fftw_free(uy), fftw_free(rx), fftw_free(ry);
  SpectralAnalyzer an(g, {false, false, false});
  Spectrum s = an.shell(v, valid);
  EXPECT_NEAR(spectral_slope(s, 4, 64), -3.0, 0.05);
}

// Physics: a Hann-windowed sine in a non-periodic box keeps its wavenumber and, by the
// energy correction, its amplitude (energy A^2/4 per unit mass for u = A sin kx).
TEST(Spectra, HannWindowedSineRecoversWavenumberAndAmplitude) {
  SampleGrid g = make_grid(2, {128, 64, 1}, 1.0 / 64, {false, false, false});
  const double A = 0.7, k0 = 2 * pi * 10 / 2.0 + 1.3;  // not on a shell centre
  std::vector<double> v(3 * g.size(), 0.0);
  std::vector<std::uint8_t> valid(g.size(), 1);
  for (std::size_t p = 0; p < g.size(); ++p) v[3 * p] = A * std::sin(k0 * g.point(p)[0] + 0.4);
  SpectralAnalyzer an(g, {true, true, false});
  Spectrum s = an.shell(v, valid);
  std::size_t peak = 0;
  for (std::size_t i = 0; i < s.E.size(); ++i)
    if (s.E[i] > s.E[peak]) peak = i;
  EXPECT_LE(std::abs(s.k[peak] - k0), 0.5 * s.dk + 1e-12);
  double e = 0;
  for (std::size_t i = peak - 3; i <= peak + 3; ++i) e += s.E[i] * s.dk;
  EXPECT_NEAR(2 * std::sqrt(e), A, 0.02 * A);
}

// Physics: the temporal spectrum of a sine (irregular sampling) peaks at its frequency
// within one bin, and the PSD integrates to its variance A^2 / 2.
TEST(Spectra, TemporalSpectrumFindsFrequency) {
  std::vector<double> t, s;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  const double f0 = 3.37, A = 1.5;
  for (int i = 0; i < 4000; ++i) {
    double ti = (i + jitter(rng)) * 0.005;
    t.push_back(ti);
    s.push_back(2.0 + A * std::sin(2 * pi * f0 * ti));
  }
  Spectrum psd = temporal_spectrum(t, s);
  EXPECT_LE(std::abs(peak_frequency(psd) - f0), psd.dk);
  EXPECT_NEAR(psd.total(), A * A / 2, 0.02 * A * A / 2);
}

// The mask-edge ramp is sin^2(pi d / (2 w)) of the Euclidean distance d (cells) to the
// nearest masked point, measured across periodic axes and not across a closed box edge.
TEST(Spectra, MaskEdgeTaperFollowsTheDistanceToTheMask) {
  SampleGrid g = make_grid(2, {16, 12, 1}, 0.1, {true, false, false});
  std::vector<std::uint8_t> valid(g.size(), 1);
  valid[g.index(0, 5, 0)] = 0;  // one masked point on the periodic seam
  const double w = 4;
  const auto m = mask_edge_taper(g, valid, w);
  auto expect = [&](double d) { return d < w ? std::pow(std::sin(pi * d / (2 * w)), 2) : 1.0; };
  EXPECT_EQ(m[g.index(0, 5, 0)], 0.0);
  EXPECT_NEAR(m[g.index(1, 5, 0)], expect(1), 1e-14);
  EXPECT_NEAR(m[g.index(15, 5, 0)], expect(1), 1e-14);            // across the periodic seam
  EXPECT_NEAR(m[g.index(14, 7, 0)], expect(std::sqrt(8.0)), 1e-14);  // diagonal, across the seam
  EXPECT_NEAR(m[g.index(0, 9, 0)], expect(4), 1e-14);
  EXPECT_NEAR(m[g.index(8, 5, 0)], 1.0, 1e-14);
  // y is not periodic: the point at y = 11 is 6 cells away (not 6 via a wrap to y = -1).
  EXPECT_NEAR(m[g.index(0, 11, 0)], 1.0, 1e-14);
  // Width 0 gives the indicator.
  const auto sharp = mask_edge_taper(g, valid, 0);
  for (std::size_t p = 0; p < g.size(); ++p) EXPECT_EQ(sharp[p], valid[p] ? 1.0 : 0.0);
}

// Physics: a smooth large-scale field around a masked disc has almost no energy at high k.
// Cutting the disc out sharply puts the indicator's step into every shell (energy above a
// quarter of Nyquist: 1.8e-3 of the total); the default 8-cell ramp (its own wavenumber
// pi / 8h, half of k_cut) must take that leakage down by more than 20x (measured 32x; a
// 4-cell ramp, whose wavenumber is k_cut itself, gives only 4x), while the spectrum still
// integrates to the (ramp-weighted) mean energy.
TEST(Spectra, MaskTaperRemovesTheDiscEdgeLeakage) {
  SampleGrid g = make_grid(2, {128, 128, 1}, 1.0 / 128, {true, true, false});
  std::vector<double> v(3 * g.size(), 0.0);
  std::vector<std::uint8_t> valid(g.size(), 1);
  for (std::size_t p = 0; p < g.size(); ++p) {
    const auto x = g.point(p);
    v[3 * p] = std::sin(2 * pi * x[1]) + 0.3;  // non-zero at the disc's edge
    v[3 * p + 1] = 0.5 * std::cos(2 * pi * x[0]);
    if (std::hypot(x[0] - 0.5, x[1] - 0.5) < 0.12) valid[p] = 0;
  }
  const double k_cut = 0.25 * pi / g.h;
  SpectralAnalyzer sharp(g, {false, false, false}, 0, 0.0);
  SpectralAnalyzer ramped(g, {false, false, false}, 0, 8.0);
  const Spectrum a = sharp.shell(v, valid), b = ramped.shell(v, valid);
  const double leak_sharp = a.above(k_cut) / a.total(), leak_ramped = b.above(k_cut) / b.total();
  EXPECT_GT(leak_sharp, 1e-4);
  EXPECT_LT(leak_ramped, leak_sharp / 20) << "sharp " << leak_sharp << " ramped " << leak_ramped;
  // Normalisation: sum E dk = sum m^2 |v|^2/2 / sum m^2.
  const auto m = mask_edge_taper(g, valid, 8.0);
  double num = 0, den = 0;
  for (std::size_t p = 0; p < g.size(); ++p) {
    num += m[p] * m[p] * 0.5 * (v[3 * p] * v[3 * p] + v[3 * p + 1] * v[3 * p + 1]);
    den += m[p] * m[p];
  }
  EXPECT_NEAR(b.total(), num / den, 1e-12 * num / den);
  // A second call with the same mask (the cached ramp) gives the same spectrum.
  const Spectrum c = ramped.shell(v, valid);
  EXPECT_EQ(c.E, b.E);
}

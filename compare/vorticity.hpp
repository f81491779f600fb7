#pragma once
// Velocity gradients, vorticity and vortex statistics on the comparison grid. Every run's
// vorticity is computed here from its resampled velocity with the same operator, so the
// APIC solver and OpenFOAM are measured the same way (never read from the files).

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include "compare/sampled_field.hpp"

namespace mpapic::compare {

// du_i/dx_j at every point, 9 per point (row-major i, j). Second-order central differences
// (periodic wrap on periodic axes); next to a free-slip side (g.side) central through the
// mirror ghost half a cell beyond the wall (tangential components even, the normal one
// odd), so a symmetry plane is differentiated like the periodic seam it mirrors; next to a
// masked point or another edge (no-slip, inflow, outflow), second-order one-sided, else
// first order; 0 along an axis with no valid neighbour.
std::vector<double> velocity_gradient(const SampleGrid& g, const std::vector<double>& velocity,
                                      const std::vector<std::uint8_t>& valid);
// curl v, 3 per point (2D: only z non-zero).
std::vector<double> vorticity(const std::vector<double>& gradient);
// Q-criterion Q = 1/2 (|Omega|^2 - |S|^2), 1 per point, with S and Omega the symmetric and
// antisymmetric parts of grad v (|A|^2 = A_ij A_ij). Q > 0 where rotation beats strain
// (Hunt, Wray & Moin 1988). In 2D it is -Q_ow / 4, Q_ow = s_n^2 + s_s^2 - omega^2 the
// Okubo-Weiss parameter (computed that way, so 2D counts match the Okubo-Weiss rule bit
// for bit). Derivation and thresholds: compare/vortex_statistics.md.
std::vector<double> q_criterion(const SampleGrid& g, const std::vector<double>& gradient);

// Connected regions (face neighbours, periodic wrap) of valid points with
// field > threshold and at least min_cells points.
int count_regions_above(const SampleGrid& g, const std::vector<double>& field,
                        const std::vector<std::uint8_t>& valid, double threshold, int min_cells);

// How vortices are counted (compare/vortex_statistics.md): regions of at least min_cells
// points (compare --vortex-min-area) with Q above 0.2 sigma_Q in 2D (the Okubo-Weiss rule
// Q_ow < -0.2 sigma_Qow) or above q_threshold_3d <|Omega|^2> in 3D ([compare] q_threshold;
// <|Omega|^2> = 1/2 <|omega|^2>, the enstrophy of metrics.md). The .md says why 1/2.
struct VortexRule {
  int min_cells = 4;
  double q_threshold_3d = 0.5;
};
// The vortex-count threshold on Q over the valid points; nullopt when the field has no
// rotation or spread at all (nothing to count).
std::optional<double> vortex_threshold(const SampleGrid& g, const std::vector<double>& q, const std::vector<double>& omega,
                                       const std::vector<std::uint8_t>& valid, const VortexRule& rule);
// Regions of Q above vortex_threshold with at least rule.min_cells points (0 without a threshold).
int count_vortices(const SampleGrid& g, const std::vector<double>& q, const std::vector<double>& omega,
                   const std::vector<std::uint8_t>& valid, const VortexRule& rule);

// Mean, variance, skewness <d^3>/sigma^3 and flatness <d^4>/sigma^4 (d = x - <x>) of the
// samples that `for_each(f)` passes to f, in two passes (so no cancellation of big means).
// Skewness and flatness 0 when the variance is 0.
struct Moments {
  double count = 0, mean = 0, variance = 0, skewness = 0, flatness = 0;
};
template <class ForEach>
Moments sample_moments(ForEach&& for_each) {
  Moments m;
  double s = 0;
  for_each([&](double x) { s += x, m.count += 1; });
  if (m.count == 0) return m;
  m.mean = s / m.count;
  double m2 = 0, m3 = 0, m4 = 0;
  for_each([&](double x) {
    const double d = x - m.mean;
    m2 += d * d, m3 += d * d * d, m4 += d * d * d * d;
  });
  m2 /= m.count, m3 /= m.count, m4 /= m.count;
  m.variance = m2;
  if (m2 > 0) m.skewness = m3 / std::pow(m2, 1.5), m.flatness = m4 / (m2 * m2);
  return m;
}

struct FieldStatistics {
  double kinetic_energy = 0, enstrophy = 0, vorticity_rms = 0, vorticity_mean = 0;
  double vorticity_skewness = 0, vorticity_flatness = 0;
  std::optional<double> microrotation_energy;
  int vortex_count = 0;
  double vorticity_max_abs = 0;  // largest |w| sample (PDF range)
  // 3D only (nullopt in 2D, where v . omega = 0 and omega has one component):
  std::optional<double> helicity;           // <v . omega>
  std::optional<double> relative_helicity;  // <v . omega> / sqrt(<|v|^2> <|omega|^2>), in [-1, 1]
  std::array<std::optional<double>, 3> component_skewness, component_flatness;  // omega_x, omega_y, omega_z
  std::optional<double> magnitude_skewness, magnitude_flatness;                 // |omega|
};

// Statistics over valid points. `omega` from vorticity(), `q` from q_criterion();
// `microrotation` may be empty.
FieldStatistics field_statistics(const SampleGrid& g, const std::vector<double>& velocity,
                                 const std::vector<double>& omega, const std::vector<double>& q,
                                 const std::vector<double>& microrotation, double theta,
                                 const std::vector<std::uint8_t>& valid, const VortexRule& rule);

// The vorticity samples the PDF uses: omega_z in 2D, the three components pooled in 3D.
template <class F>
void for_each_vorticity_sample(const SampleGrid& g, const std::vector<double>& omega,
                               const std::vector<std::uint8_t>& valid, F&& f) {
  for (std::size_t p = 0; p < valid.size(); ++p) {
    if (!valid[p]) continue;
    if (g.dim == 2)
      f(omega[3 * p + 2]);
    else
      for (int c = 0; c < 3; ++c) f(omega[3 * p + c]);
  }
}

}  // namespace mpapic::compare

#pragma once
// Velocity gradients, vorticity and vortex statistics on the comparison grid. Every run's
// vorticity is computed here from its resampled velocity with the same operator, so the
// APIC solver and OpenFOAM are measured the same way (never read from the files).

#include <cstdint>
#include <optional>
#include <vector>

#include "compare/sampled_field.hpp"

namespace mpapic::compare {

// du_i/dx_j at every point, 9 per point (row-major i, j). Second-order central differences
// (periodic wrap on periodic axes); next to a masked point or an edge, second-order
// one-sided, else first order; 0 along an axis with no valid neighbour.
std::vector<double> velocity_gradient(const SampleGrid& g, const std::vector<double>& velocity,
                                      const std::vector<std::uint8_t>& valid);
// curl v, 3 per point (2D: only z non-zero).
std::vector<double> vorticity(const std::vector<double>& gradient);
// Okubo-Weiss Q = s_n^2 + s_s^2 - omega^2 (2D) or lambda2 of S^2 + Omega^2 (3D), 1 per point.
std::vector<double> vortex_indicator(const SampleGrid& g, const std::vector<double>& gradient);

// Connected regions (face neighbours, periodic wrap) of valid points with
// indicator < threshold and at least min_cells points.
int count_regions_below(const SampleGrid& g, const std::vector<double>& indicator,
                        const std::vector<std::uint8_t>& valid, double threshold, int min_cells);
// The vortex count of the spec: 2D threshold -0.2 sigma_Q (standard deviation of Q over
// valid points), 3D lambda2 < 0.
int count_vortices(const SampleGrid& g, const std::vector<double>& indicator,
                   const std::vector<std::uint8_t>& valid, int min_cells);

struct FieldStatistics {
  double kinetic_energy = 0, enstrophy = 0, vorticity_rms = 0, vorticity_mean = 0;
  double vorticity_skewness = 0, vorticity_flatness = 0;
  std::optional<double> microrotation_energy;
  int vortex_count = 0;
  double vorticity_max_abs = 0;  // largest |w| sample (PDF range)
};

// Statistics over valid points. `omega` from vorticity(); `microrotation` may be empty.
FieldStatistics field_statistics(const SampleGrid& g, const std::vector<double>& velocity,
                                 const std::vector<double>& omega, const std::vector<double>& indicator,
                                 const std::vector<double>& microrotation, double theta,
                                 const std::vector<std::uint8_t>& valid, int min_cells);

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

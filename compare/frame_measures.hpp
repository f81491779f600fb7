#pragma once
// compare's third stage: everything measured on one run at one comparison time, for each
// region (whole, bulk, band: compare/regions.hpp): FRAME in data_formats/metrics.md.

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "compare/regions.hpp"
#include "compare/sampled_field.hpp"
#include "compare/spectra.hpp"
#include "compare/vorticity.hpp"  // VortexRule

namespace mpapic::compare {

// The per-frame quantities, in the column order of series.csv.
inline const std::vector<std::string> frame_keys = {
    "kinetic_energy", "enstrophy", "vorticity_rms", "vorticity_mean", "vorticity_skewness", "vorticity_flatness",
    "microrotation_energy", "vortex_count", "high_k_energy", "error_velocity_l2", "error_velocity_max",
    "error_vorticity_l2", "error_vorticity_max", "error_velocity_l2_rel", "error_vorticity_l2_rel",
    // 3D only (null in 2D):
    "helicity", "relative_helicity", "vorticity_skewness_x", "vorticity_skewness_y", "vorticity_skewness_z",
    "vorticity_flatness_x", "vorticity_flatness_y", "vorticity_flatness_z", "vorticity_magnitude_skewness",
    "vorticity_magnitude_flatness"};

// One region's values, indexed like frame_keys; nullopt: does not apply (the errors of the
// reference, OpenFOAM's microrotation) or could not be computed (an empty region).
struct RegionValues {
  std::vector<std::optional<double>> value = std::vector<std::optional<double>>(frame_keys.size());
  std::optional<double> operator[](const std::string& key) const;
};

struct FrameSpectrum {
  std::string kind;    // shell | x | y | z | window
  std::string signal;  // velocity | microrotation
  Region region;
  Spectrum spectrum;
};

struct FrameMeasures {
  double time = 0;
  std::array<RegionValues, 3> region;   // indexed by Region
  std::vector<double> omega;            // vorticity, 3 per point (for the PDFs, images, errors)
  std::vector<double> q;                // Q-criterion, 1 per point (compare/vortex_statistics.md)
  std::vector<FrameSpectrum> spectra;
  const RegionValues& operator[](Region r) const { return region[std::size_t(r)]; }
};

// What stays the same from frame to frame: the grid, the FFTW plans, the settings.
class FrameMeasurer {
 public:
  FrameMeasurer(const SampleGrid& grid, double k_cut, double theta, const VortexRule& vortex_rule,
                const std::vector<double>& window, double mask_taper = 0.0);
  ~FrameMeasurer();
  // `reference` (its frame and its measures) is given for test runs: the error keys.
  FrameMeasures measure(const SampledFrame& frame, const RegionMasks& masks, const SampledFrame* reference = nullptr,
                        const FrameMeasures* reference_measures = nullptr);
  const SampleGrid& grid() const { return grid_; }

 private:
  SampleGrid grid_;
  double k_cut_, theta_;
  VortexRule vortex_rule_;
  std::unique_ptr<SpectralAnalyzer> full_, windowed_;
  std::optional<GridWindow> window_;
};

}  // namespace mpapic::compare

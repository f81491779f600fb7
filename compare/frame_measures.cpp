#include "compare/frame_measures.hpp"

#include <algorithm>
#include <cmath>

#include "compare/vorticity.hpp"

namespace mpapic::compare {

std::optional<double> RegionValues::operator[](const std::string& key) const {
  auto it = std::find(frame_keys.begin(), frame_keys.end(), key);
  return it == frame_keys.end() ? std::nullopt : value[it - frame_keys.begin()];
}

FrameMeasurer::FrameMeasurer(const SampleGrid& grid, double k_cut, double theta, const VortexRule& vortex_rule,
                             const std::vector<double>& window, double mask_taper)
    : grid_(grid), k_cut_(k_cut), theta_(theta), vortex_rule_(vortex_rule) {
  std::array<bool, 3> taper{};
  for (int a = 0; a < grid.dim; ++a) taper[a] = !grid.periodic[a];
  full_ = std::make_unique<SpectralAnalyzer>(grid, taper, 0, mask_taper);
  if (!window.empty()) {
    window_ = grid_window(grid, window);
    std::array<bool, 3> all{};
    for (int a = 0; a < grid.dim; ++a) all[a] = true;
    windowed_ = std::make_unique<SpectralAnalyzer>(window_->grid, all, 0, mask_taper);
  }
}

FrameMeasurer::~FrameMeasurer() = default;

FrameMeasures FrameMeasurer::measure(const SampledFrame& f, const RegionMasks& masks, const SampledFrame* ref,
                                     const FrameMeasures* ref_m) {
  FrameMeasures out;
  out.time = f.time;
  const auto& whole = masks[Region::whole];
  const auto grad = velocity_gradient(grid_, f.velocity, whole);
  out.omega = vorticity(grad);
  out.q = q_criterion(grid_, grad);
  const auto& q = out.q;
  auto idx = [](const char* key) { return std::size_t(std::find(frame_keys.begin(), frame_keys.end(), key) - frame_keys.begin()); };

  for (Region r : all_regions) {
    const auto& m = masks[r];
    RegionValues& v = out.region[std::size_t(r)];
    if (r == Region::bulk && m == whole) {
      // No band (a periodic box without solids, or wall_band = 0): the bulk is the whole,
      // every number the same; copied, not measured twice.
      v = out.region[std::size_t(Region::whole)];
      const std::size_t count = out.spectra.size();
      for (std::size_t i = 0; i < count; ++i)
        if (out.spectra[i].region == Region::whole) {
          FrameSpectrum copy = out.spectra[i];
          copy.region = Region::bulk;
          out.spectra.push_back(std::move(copy));
        }
      continue;
    }
    const std::size_t n = std::count(m.begin(), m.end(), 1);
    if (n > 0) {
      FieldStatistics st = field_statistics(grid_, f.velocity, out.omega, q, f.microrotation, theta_, m, vortex_rule_);
      Spectrum shell = full_->shell(f.velocity, m);
      v.value[idx("kinetic_energy")] = st.kinetic_energy;
      v.value[idx("enstrophy")] = st.enstrophy;
      v.value[idx("vorticity_rms")] = st.vorticity_rms;
      v.value[idx("vorticity_mean")] = st.vorticity_mean;
      v.value[idx("vorticity_skewness")] = st.vorticity_skewness;
      v.value[idx("vorticity_flatness")] = st.vorticity_flatness;
      v.value[idx("microrotation_energy")] = st.microrotation_energy;
      v.value[idx("vortex_count")] = st.vortex_count;
      v.value[idx("high_k_energy")] = shell.above(k_cut_);
      v.value[idx("helicity")] = st.helicity;
      v.value[idx("relative_helicity")] = st.relative_helicity;
      for (int c = 0; c < 3; ++c) {
        v.value[idx("vorticity_skewness_x") + c] = st.component_skewness[c];
        v.value[idx("vorticity_flatness_x") + c] = st.component_flatness[c];
      }
      v.value[idx("vorticity_magnitude_skewness")] = st.magnitude_skewness;
      v.value[idx("vorticity_magnitude_flatness")] = st.magnitude_flatness;
      out.spectra.push_back({"shell", "velocity", r, std::move(shell)});
      if (!f.microrotation.empty()) {
        // Scaled by Theta: sum E dk = Theta/2 <|w|^2>, the microrotation_energy (spectra.md).
        Spectrum micro = full_->shell(f.microrotation, m, microrotation_components(grid_.dim));
        for (double& e : micro.E) e *= theta_;
        out.spectra.push_back({"shell", "microrotation", r, std::move(micro)});
      }
      for (int a = 0; a < grid_.dim; ++a)
        if (grid_.periodic[a]) out.spectra.push_back({std::string(1, "xyz"[a]), "velocity", r, full_->line(f.velocity, m, a)});
      if (ref && ref_m) {
        // Against the reference on the same points: L2 (mean over the region) and max.
        double ev = 0, evm = 0, ew = 0, ewm = 0, rv = 0, rw = 0;
        for (std::size_t p = 0; p < m.size(); ++p) {
          if (!m[p]) continue;
          double dv = 0, dw = 0;
          for (int c = 0; c < 3; ++c) {
            const double a = f.velocity[3 * p + c] - ref->velocity[3 * p + c];
            const double b = out.omega[3 * p + c] - ref_m->omega[3 * p + c];
            dv += a * a, dw += b * b;
            rv += ref->velocity[3 * p + c] * ref->velocity[3 * p + c];
            rw += ref_m->omega[3 * p + c] * ref_m->omega[3 * p + c];
          }
          ev += dv, ew += dw, evm = std::max(evm, std::sqrt(dv)), ewm = std::max(ewm, std::sqrt(dw));
        }
        v.value[idx("error_velocity_l2")] = std::sqrt(ev / double(n));
        v.value[idx("error_velocity_max")] = evm;
        v.value[idx("error_vorticity_l2")] = std::sqrt(ew / double(n));
        v.value[idx("error_vorticity_max")] = ewm;
        if (rv > 0) v.value[idx("error_velocity_l2_rel")] = std::sqrt(ev / rv);
        if (rw > 0) v.value[idx("error_vorticity_l2_rel")] = std::sqrt(ew / rw);
      }
    }
  }
  if (windowed_) {
    std::vector<double> wv;
    std::vector<std::uint8_t> wm;
    crop(grid_, *window_, f.velocity, whole, wv, wm);
    if (std::count(wm.begin(), wm.end(), 1) > 0) out.spectra.push_back({"window", "velocity", Region::whole, windowed_->shell(wv, wm)});
  }
  return out;
}

}  // namespace mpapic::compare

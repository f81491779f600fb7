#include "compare/compare_runs.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <map>
#include <memory>
#include <numbers>
#include <set>
#include <tuple>

#include "compare/benchmarks.hpp"
#include "compare/energy_budget.hpp"
#include "compare/field_images.hpp"
#include "compare/frame_measures.hpp"
#include "compare/regions.hpp"
#include "compare/time_average.hpp"
#include "compare/vorticity.hpp"
#include "data_formats/case_file.hpp"
#include "data_formats/file_write.hpp"
#include "data_formats/metrics.hpp"
#include "data_formats/provenance.hpp"
#include "mpapic_version.hpp"

namespace mpapic::compare {
namespace fs = std::filesystem;
using nlohmann::json;

// ---------------------------------------------------------------- stage 2: times

Timeline comparison_times(const std::vector<std::vector<double>>& run_times, double output_interval, double average_from) {
  Timeline tl;
  tl.eps = 1e-9 * std::max(output_interval, 1e-12) + 1e-12;
  for (double t : run_times.at(0)) {
    bool inside = true;
    for (std::size_t r = 1; r < run_times.size(); ++r)
      inside = inside && !run_times[r].empty() && t >= run_times[r].front() - tl.eps && t <= run_times[r].back() + tl.eps;
    if (inside) tl.times.push_back(t);
  }
  if (tl.times.empty()) throw InputError("compare: the reference's output times do not overlap every test run's");
  tl.averaged.resize(tl.times.size());
  for (std::size_t i = 0; i < tl.times.size(); ++i) tl.averaged[i] = tl.times[i] >= average_from - tl.eps;
  if (std::find(tl.averaged.begin(), tl.averaged.end(), true) == tl.averaged.end())
    std::fill(tl.averaged.begin(), tl.averaged.end(), true);
  const std::size_t first = std::find(tl.averaged.begin(), tl.averaged.end(), true) - tl.averaged.begin();
  tl.average_start = tl.times[first];
  tl.image_frames = {first};
  if (first + 1 != tl.times.size()) tl.image_frames.push_back(tl.times.size() - 1);
  return tl;
}

// ---------------------------------------------------------------- stage 4: averages

json average_json(const std::vector<double>& series, const std::vector<bool>& averaged) {
  std::vector<double> x;
  for (std::size_t i = 0; i < series.size(); ++i)
    if (averaged[i]) x.push_back(series[i]);
  auto a = time_average(x);
  if (!a) return nullptr;
  return {{"mean", a->mean}, {"standard_error", json_number(a->standard_error)}, {"effective_samples", a->effective_samples}};
}

json ratio_json(const std::vector<double>& test, const std::vector<double>& reference, const std::vector<bool>& averaged) {
  std::vector<double> a, b;
  for (std::size_t i = 0; i < test.size(); ++i)
    if (averaged[i]) a.push_back(test[i]), b.push_back(reference[i]);
  auto r = ratio_of_means(a, b);
  if (!r) return nullptr;
  return {{"ratio", r->value}, {"standard_error", json_number(r->standard_error)}};
}

// ---------------------------------------------------------------- stage 5: image ranges

double robust_range(const std::vector<const std::vector<double>*>& fields, const std::vector<std::uint8_t>& use,
                    double percentile) {
  std::vector<double> a;
  for (auto* f : fields)
    for (std::size_t q = 0; q < use.size(); ++q)
      if (use[q] && std::isfinite((*f)[q])) a.push_back(std::abs((*f)[q]));
  if (a.empty()) return 1.0;
  std::size_t k = std::min(a.size() - 1, std::size_t(std::clamp(percentile, 0.0, 1.0) * double(a.size() - 1) + 0.5));
  std::nth_element(a.begin(), a.begin() + k, a.end());
  return a[k] > 0 ? a[k] : 1.0;
}

namespace {

// ---------------------------------------------------------------- stage 1: runs

struct Inputs {
  Case cs;
  std::string case_source;
  SampleGrid grid;
  std::vector<std::uint8_t> case_mask;
  double fluid_volume = 0;
  std::vector<std::unique_ptr<RunSeries>> runs;  // [0] the reference
  std::vector<std::optional<RecordedCase>> recorded;
};

std::string unique_label(const fs::path& dir, std::set<std::string>& taken) {
  const fs::path abs = fs::absolute(dir).lexically_normal();
  std::string base = abs.filename().string();
  if (base.empty()) base = abs.parent_path().filename().string();
  std::string label = base;
  for (int n = 2; taken.count(label); ++n) label = base + "_" + std::to_string(n);
  taken.insert(label);
  return label;
}

Inputs open_inputs(const CompareOptions& opt) {
  if (opt.tests.empty()) throw InputError("compare: at least one --test run is needed");
  std::vector<fs::path> dirs = {opt.reference};
  dirs.insert(dirs.end(), opt.tests.begin(), opt.tests.end());
  Inputs in;
  std::vector<json> run_jsons;
  for (auto& d : dirs) {
    if (!fs::is_directory(d)) throw InputError(d.string() + ": no such run directory");
    run_jsons.push_back(read_run_json(d));
    in.recorded.push_back(recorded_case(run_jsons.back(), d));
  }
  if (opt.case_file) {
    if (!fs::exists(*opt.case_file)) throw InputError(opt.case_file->string() + ": no such case file");
    in.cs = load_case(*opt.case_file, opt.overrides);  // CaseError propagates (exit 2)
    in.case_source = fs::absolute(*opt.case_file).lexically_normal().string();
  } else {
    for (auto& rc : in.recorded)
      if (rc) {
        in.cs = rc->c, in.case_source = rc->source;
        break;
      }
    if (in.case_source.empty()) throw InputError("compare: no --case given and no run.json records its case");
    if (!opt.overrides.empty()) throw InputError("compare: --set needs --case");
  }
  in.grid = sample_grid(in.cs.domain);
  in.case_mask = case_fluid_mask(in.cs);
  in.fluid_volume = double(std::count(in.case_mask.begin(), in.case_mask.end(), 1)) * std::pow(in.grid.h, in.grid.dim);
  std::set<std::string> labels;
  for (std::size_t r = 0; r < dirs.size(); ++r) {
    auto run = open_run(dirs[r], in.grid, opt.foam_velocity);
    run->run_json = run_jsons[r];
    run->label = unique_label(dirs[r], labels);
    if (run->times.empty()) throw InputError(dirs[r].string() + ": the run has no frames");
    in.runs.push_back(std::move(run));
  }
  return in;
}

// ---------------------------------------------------------------- stage 3: measure

// One run's frames, measured, and what its time means and PDFs need.
struct RunMeasures {
  std::array<std::map<std::string, std::vector<double>>, 3> series;  // [region][key] per comparison time (NaN: null)
  std::map<std::tuple<std::string, std::string, Region>, Spectrum> spectrum_sum;  // (kind, signal, region) over averaged frames
  int averaged = 0;
  // Vorticity samples per [region][set] (compare/vortex_statistics.md, pdf.csv): set c < 3
  // omega_c in 3D (omega_z alone as set 0 in 2D), set 3 |omega| (3D).
  std::array<std::array<std::vector<float>, 4>, 3> pdf_pooled, pdf_last;
  std::vector<SpectrumRow> spectrum_rows;
  std::vector<std::vector<double>> image_omega;  // omega_z slice per image time
  // 3D: |v| and |omega| slices per image time; Q over the whole grid at the last image
  // time (masked points 0) with its vortex threshold over the whole region.
  std::vector<std::vector<double>> image_speed, image_vorticity_magnitude;
  std::vector<float> last_q;
  std::optional<double> last_q_threshold;
};

struct Measured {
  std::vector<RunMeasures> run;
  std::vector<std::vector<std::uint8_t>> image_valid, image_bulk;  // slices per image time
  std::vector<float> last_valid;  // 3D: the common mask over the whole grid at the last image time
  std::size_t fluid_points = 0, bulk_points = 0, band_points = 0;
  double pdf_max = 0, pdf_magnitude_max = 0;  // largest |omega_c| and |omega| over all runs and times
  std::size_t pdf_stride = 1;
};

void add_spectrum(std::map<std::tuple<std::string, std::string, Region>, Spectrum>& sum, const FrameSpectrum& s) {
  auto key = std::make_tuple(s.kind, s.signal, s.region);
  auto it = sum.find(key);
  if (it == sum.end()) {
    sum[key] = s.spectrum;
    return;
  }
  if (it->second.E.size() < s.spectrum.E.size()) it->second.E.resize(s.spectrum.E.size(), 0.0), it->second.k = s.spectrum.k;
  for (std::size_t i = 0; i < s.spectrum.E.size(); ++i) it->second.E[i] += s.spectrum.E[i];
}

// The z-middle slice of a per-point field (component c of `comps`) or of a mask.
template <class T>
std::vector<T> slice_of(const SampleGrid& g, const std::vector<T>& field, int comps, int c) {
  std::vector<T> s(std::size_t(g.n[0]) * g.n[1]);
  const int kz = g.n[2] / 2;
  for (int j = 0; j < g.n[1]; ++j)
    for (int i = 0; i < g.n[0]; ++i) s[std::size_t(j) * g.n[0] + i] = field[comps * g.index(i, j, kz) + c];
  return s;
}

Measured measure_runs(Inputs& in, const Timeline& tl, const CompareOptions& opt) {
  const auto& cs = in.cs;
  const SampleGrid& grid = in.grid;
  const double k_cut = cs.compare.high_k_fraction * std::numbers::pi / grid.h;
  const VortexRule rule{opt.vortex_min_area, cs.compare.q_threshold};
  FrameMeasurer measurer(grid, k_cut, cs.micropolar.theta, rule, cs.compare.window, cs.compare.mask_taper);
  Measured ms;
  ms.run.resize(in.runs.size());
  const std::size_t n_avg = std::count(tl.averaged.begin(), tl.averaged.end(), true);
  const std::size_t per_frame = (grid.dim == 2 ? 1 : 4) * grid.size();
  ms.pdf_stride = std::max<std::size_t>(1, (per_frame * n_avg + 16000000 - 1) / 16000000);  // <= 16 M pooled samples

  for (std::size_t fi = 0; fi < tl.times.size(); ++fi) {
    const double t = tl.times[fi];
    std::vector<SampledFrame> fr;
    for (auto& run : in.runs) fr.push_back(run->at(t, tl.eps));
    std::vector<std::uint8_t> valid = in.case_mask;  // the common mask
    for (auto& f : fr)
      for (std::size_t p = 0; p < valid.size(); ++p) valid[p] = valid[p] && f.valid[p];
    const RegionMasks masks = region_masks(grid, valid, cs.compare.wall_band);
    ms.fluid_points = std::count(valid.begin(), valid.end(), 1);
    ms.bulk_points = std::count(masks[Region::bulk].begin(), masks[Region::bulk].end(), 1);
    ms.band_points = std::count(masks[Region::band].begin(), masks[Region::band].end(), 1);
    if (ms.fluid_points == 0) throw InputError("compare: every grid point is masked at t = " + std::to_string(t));
    const bool image = std::find(tl.image_frames.begin(), tl.image_frames.end(), fi) != tl.image_frames.end();
    if (image) {
      ms.image_valid.push_back(slice_of(grid, valid, 1, 0));
      ms.image_bulk.push_back(slice_of(grid, masks[Region::bulk].empty() ? valid : masks[Region::bulk], 1, 0));
      if (grid.dim == 3 && fi == tl.image_frames.back()) ms.last_valid.assign(valid.begin(), valid.end());
    }

    char head[96];
    std::snprintf(head, sizeof head, "[compare] frame %zu/%zu t = %.6g", fi + 1, tl.times.size(), t);
    std::string line = head;
    FrameMeasures ref;
    for (std::size_t r = 0; r < in.runs.size(); ++r) {
      FrameMeasures m = r == 0 ? measurer.measure(fr[0], masks) : measurer.measure(fr[r], masks, &fr[0], &ref);
      RunMeasures& rm = ms.run[r];
      for (Region g : all_regions)
        for (std::size_t k = 0; k < frame_keys.size(); ++k)
          rm.series[std::size_t(g)][frame_keys[k]].push_back(m[g].value[k].value_or(std::nan("")));
      for (auto& s : m.spectra) {
        for (std::size_t i = 0; i < s.spectrum.k.size(); ++i)
          rm.spectrum_rows.push_back({in.runs[r]->label, region_name(s.region), s.kind, s.signal, t, s.spectrum.k[i], s.spectrum.E[i]});
        if (tl.averaged[fi]) add_spectrum(rm.spectrum_sum, s);
      }
      const bool last = fi + 1 == tl.times.size();
      for (Region g : all_regions) {
        const auto& mask = masks[g];
        const int sets = grid.dim == 2 ? 1 : 4;
        for (int set = 0; set < sets; ++set) {
          std::size_t counter = 0;
          auto& pooled = rm.pdf_pooled[std::size_t(g)][set];
          auto& final_frame = rm.pdf_last[std::size_t(g)][set];
          if (last) final_frame.clear();
          double& top = set == 3 ? ms.pdf_magnitude_max : ms.pdf_max;
          for (std::size_t p = 0; p < mask.size(); ++p) {
            if (!mask[p]) continue;
            const double* w = &m.omega[3 * p];
            const double x = grid.dim == 2 ? w[2] : set < 3 ? w[set] : std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
            top = std::max(top, std::abs(x));
            if (tl.averaged[fi] && counter % ms.pdf_stride == 0) pooled.push_back(float(x));
            if (last) final_frame.push_back(float(x));
            ++counter;
          }
        }
      }
      if (tl.averaged[fi]) ++rm.averaged;
      if (image) {
        rm.image_omega.push_back(slice_of(grid, m.omega, 3, 2));
        if (grid.dim == 3) {
          std::vector<double> speed(grid.size()), wmag(grid.size());
          for (std::size_t p = 0; p < grid.size(); ++p) {
            const double* v = &fr[r].velocity[3 * p];
            const double* w = &m.omega[3 * p];
            speed[p] = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
            wmag[p] = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
          }
          rm.image_speed.push_back(slice_of(grid, speed, 1, 0));
          rm.image_vorticity_magnitude.push_back(slice_of(grid, wmag, 1, 0));
          if (fi == tl.image_frames.back()) {
            rm.last_q.assign(m.q.begin(), m.q.end());
            for (std::size_t p = 0; p < grid.size(); ++p)
              if (!valid[p]) rm.last_q[p] = 0.0f;
            rm.last_q_threshold = vortex_threshold(grid, m.q, m.omega, valid, rule);
          }
        }
      }
      char buf[160];
      std::snprintf(buf, sizeof buf, "  %s: KE %.4g, enstrophy %.4g, vortices %.0f", in.runs[r]->label.c_str(),
                    m[Region::whole]["kinetic_energy"].value_or(0), m[Region::whole]["enstrophy"].value_or(0),
                    m[Region::whole]["vortex_count"].value_or(0));
      line += buf;
      if (r == 0) ref = std::move(m);
    }
    if (opt.progress) *opt.progress << line << std::endl;
  }
  return ms;
}

// ---------------------------------------------------------------- stage 4: summarise

json parameters_of(const Case& c, const std::string& solver, const std::vector<std::string>& overrides) {
  json p;
  p["nu"] = c.fluid.nu;
  if (solver == "openfoam") {
    p["openfoam_solver"] = c.openfoam.solver;
    p["mesh"] = c.openfoam.mesh == FoamMesh::matched ? "matched" : "bodyfitted";
  } else {
    const auto& m = c.micropolar;
    p["model"] = m.model == MicropolarModel::graphics ? "graphics" : "eringen";
    p["nu_t"] = m.nu_t;
    p["theta"] = m.theta;
    p["gamma"] = m.gamma;
    p["scheme"] = exchange_scheme_name(m.scheme);
    p["exchange_on"] = m.exchange_on == ExchangeOn::grid ? "grid" : "particle";
  }
  p["overrides"] = overrides;
  return p;
}

// The quantities whose ratios say how much turbulence a run adds (metrics.md).
constexpr const char* added_quantities[] = {"high_k_energy", "enstrophy", "vortex_count"};

// The plain APIC run (nu_t = 0) among the tests, if any: the other half of the question.
std::optional<std::size_t> baseline_run(const json& run_docs) {
  for (std::size_t i = 0; i < run_docs.size(); ++i) {
    const json& rd = run_docs[i];
    const json& p = rd["parameters"];
    if (rd["solver"] == "apic" && p.contains("nu_t") && p["nu_t"].is_number() && p["nu_t"].get<double>() == 0) return i;
  }
  return std::nullopt;
}

struct Flat {
  json map = json::object();
  void put(const std::string& label, const std::string& key, const json& v) {
    if (v.is_number()) map[label + "." + key] = v;
  }
  // An AVERAGE or RATIO object: the value and "<key>_stderr".
  void put_estimate(const std::string& label, const std::string& key, const json& est, const char* value_key) {
    if (!est.is_object()) return;
    put(label, key, est[value_key]);
    put(label, key + "_stderr", est["standard_error"]);
  }
};

// The Taylor-Green decay's headline numbers (benchmarks.hpp dissipation_of) as flat metrics.
void put_dissipation(const std::string& label, const json& d, Flat& flat) {
  if (!d.is_object()) return;
  flat.put(label, "dissipation_peak", d["peak"]["value"]);
  flat.put(label, "dissipation_peak_time", d["peak"]["time"]);
  flat.put(label, "enstrophy_dissipation_peak", d["enstrophy_peak"]["value"]);
  flat.put(label, "enstrophy_dissipation_peak_time", d["enstrophy_peak"]["time"]);
  if (!d["reference"].is_object()) return;
  for (auto k : {"peak_ratio", "peak_time_shift", "dissipation_error_l2", "enstrophy_dissipation_error_l2", "kinetic_energy_error_l2"})
    if (d["reference"].contains(k)) flat.put(label, std::string("dns_") + k, d["reference"][k]);
}

json run_document(const Inputs& in, const Timeline& tl, const Measured& ms, std::size_t r, Flat& flat,
                  std::vector<SpectrumRow>& spectrum_rows) {
  const RunSeries& run = *in.runs[r];
  const RunMeasures& rm = ms.run[r];
  json rd;
  rd["label"] = run.label;
  rd["role"] = r == 0 ? "reference" : "test";
  rd["solver"] = run.solver;
  rd["path"] = fs::absolute(run.dir).lexically_normal().string();
  rd["frames_read"] = run.times.size();
  rd["parameters"] = parameters_of(in.recorded[r] ? in.recorded[r]->c : in.cs, run.solver, recorded_overrides(run.run_json));
  rd["record"] = solver_record(run);
  json frames = json::array();
  for (std::size_t i = 0; i < tl.times.size(); ++i) {
    json f = {{"time", tl.times[i]}};
    for (Region g : all_regions) {
      json v;
      for (auto& k : frame_keys) v[k] = json_number(rm.series[std::size_t(g)].at(k)[i]);
      f[region_name(g)] = v;
    }
    frames.push_back(f);
  }
  rd["frames"] = frames;
  json summary = {{"from", tl.average_start}, {"to", tl.times.back()}, {"frames_averaged", rm.averaged}};
  for (Region g : all_regions) {
    json s;
    const std::string prefix = g == Region::whole ? "" : std::string(region_name(g)) + "_";
    for (auto& k : frame_keys) {
      s[k] = average_json(rm.series[std::size_t(g)].at(k), tl.averaged);
      flat.put_estimate(run.label, prefix + k, s[k], "mean");
    }
    summary[region_name(g)] = s;
  }
  rd["summary"] = summary;
  flat.put(run.label, "final_kinetic_energy", json_number(rm.series[0].at("kinetic_energy").back()));
  flat.put(run.label, "final_enstrophy", json_number(rm.series[0].at("enstrophy").back()));

  json budget = run.solver == "apic" ? energy_budget(run.run_json, in.fluid_volume) : json(nullptr);
  rd["energy_budget"] = budget;
  if (budget.is_object()) {
    for (auto k : {"injection", "dissipation", "predicted_exchange_change", "total_change"}) flat.put(run.label, std::string("energy_") + k, budget[k]);
    if (budget["measured_change"].is_object())
      for (auto& [ph, v] : budget["measured_change"].items()) flat.put(run.label, "energy_measured_change_" + ph, v);
  }
  const double from = tl.average_start - tl.eps;
  json bench = benchmark_of(run.dir, in.cs, from, run.label, spectrum_rows);
  rd["benchmark"] = bench;
  if (bench.is_object()) {
    for (auto k : {"cd_mean", "cd_max", "cl_max", "cl_amplitude", "strouhal", "cd_max_filtered", "cl_max_filtered",
                   "crossing_strouhal"})
      flat.put(run.label, k, bench[k]);
    // The lift's noise floor above the third harmonic, so `mpapic check` can gate it too.
    const json& psd = bench.contains("lift_psd") ? bench["lift_psd"] : bench;
    if (psd.is_object() && psd.contains("floor") && psd["floor"].is_object()) {
      flat.put(run.label, "lift_psd_floor", psd["floor"]["median"]);
      flat.put(run.label, "lift_psd_floor_ratio", psd["floor"]["ratio"]);
    }
  }
  rd["probes"] = probes_of(run.dir, in.cs, from, run.label, spectrum_rows);
  rd["dissipation"] = dissipation_of(tl.times, rm.series[0].at("kinetic_energy"), rm.series[0].at("enstrophy"),
                                     in.recorded[r] ? in.recorded[r]->c : in.cs);
  put_dissipation(run.label, rd["dissipation"], flat);
  return rd;
}

// Ratios of the bulk time means, test / reference and test / the nu_t = 0 run, with
// their standard errors (metrics.md ADDED).
void added_turbulence(const Measured& ms, const std::vector<std::string>& labels, json& run_docs, Flat& flat,
                      const Timeline& tl) {
  const auto base = baseline_run(run_docs);
  const std::size_t bulk = std::size_t(Region::bulk);
  for (std::size_t i = 0; i < run_docs.size(); ++i) {
    const std::size_t r = i + 1;  // run index (0: the reference)
    json at = {{"region", "bulk"}, {"reference", labels[0]}, {"nut0", base ? json(labels[*base + 1]) : json(nullptr)}};
    json vs_ref = json::object(), vs_base = (base && *base != i) ? json::object() : json(nullptr);
    for (auto q : added_quantities) {
      const auto& mine = ms.run[r].series[bulk].at(q);
      vs_ref[q] = ratio_json(mine, ms.run[0].series[bulk].at(q), tl.averaged);
      flat.put_estimate(labels[r], std::string("ratio_") + q, vs_ref[q], "ratio");
      if (vs_base.is_object()) {
        vs_base[q] = ratio_json(mine, ms.run[*base + 1].series[bulk].at(q), tl.averaged);
        flat.put_estimate(labels[r], std::string("ratio_") + q + "_vs_nut0", vs_base[q], "ratio");
      }
    }
    at["vs_reference"] = vs_ref;
    at["vs_nut0"] = vs_base;
    run_docs[i]["added_turbulence"] = at;
  }
}

json benchmark_checks(const Case& cs, const json& doc, const std::vector<std::string>& labels) {
  json checks = json::array();
  for (auto& [q, iv] : cs.benchmark)
    for (std::size_t r = 0; r < labels.size(); ++r) {
      const json& b = r == 0 ? doc["reference"]["benchmark"] : doc["runs"][r - 1]["benchmark"];
      if (!b.is_object() || !b.contains(q) || !b[q].is_number()) continue;
      const double v = b[q].get<double>();
      checks.push_back({{"quantity", q}, {"run", labels[r]}, {"value", v}, {"low", iv.first}, {"high", iv.second},
                        {"pass", v >= iv.first && v <= iv.second}});
    }
  return checks;
}

// ---------------------------------------------------------------- stage 5: images

std::string number_tag(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", t);
  return buf;
}
std::string time_tag(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "t%.4f", t);
  return buf;
}

// A slice as numbers: x, y, in_bulk, then one column per run (empty: masked), x fastest.
void write_slice_csv(const fs::path& file, const SampleGrid& g, const std::vector<std::uint8_t>& bulk,
                     const std::vector<std::string>& labels, const std::vector<std::vector<double>>& panels) {
  std::ostringstream f;
  f << "x,y,bulk";
  for (auto& l : labels) f << "," << l;
  f << "\n";
  for (int j = 0; j < g.n[1]; ++j)
    for (int i = 0; i < g.n[0]; ++i) {
      const std::size_t q = std::size_t(j) * g.n[0] + i;
      f << csv_number(g.origin[0] + i * g.h) << "," << csv_number(g.origin[1] + j * g.h) << "," << int(bulk[q]);
      for (auto& p : panels) f << "," << csv_number(p[q]);
      f << "\n";
    }
  write_text_file(file, f.str());
}

// The slices as numbers (for the report's axes and colour bars) and as PNGs. Colour range
// of the vorticity: the 99.5th percentile of |omega_z| over the bulk of every run; one
// range for all difference panels at one time, from the bulk of all differences. 3D adds
// the |v| and |omega| slices (numbers only; the report draws them) and, at the last image
// time, each run's Q over the whole grid for the report's isosurfaces.
json write_images(const Inputs& in, const Timeline& tl, const Measured& ms, const fs::path& out) {
  json images = json::array();
  std::vector<std::string> labels;
  for (auto& run : in.runs) labels.push_back(run->label);
  const SampleGrid& g = in.grid;
  constexpr double percentile = 0.995;
  const json extent = {g.origin[0] - 0.5 * g.h, g.origin[0] + (g.n[0] - 0.5) * g.h, g.origin[1] - 0.5 * g.h,
                       g.origin[1] + (g.n[1] - 0.5) * g.h};
  const json slice_z = g.dim == 3 ? json(g.origin[2] + (g.n[2] / 2) * g.h) : json(nullptr);
  for (std::size_t ii = 0; ii < ms.image_valid.size(); ++ii) {
    const double t = tl.times[tl.image_frames[ii]];
    const auto& valid = ms.image_valid[ii];
    auto masked_panels = [&](auto member) {
      std::vector<std::vector<double>> panels;
      for (auto& rm : ms.run) {
        panels.push_back((rm.*member)[ii]);
        for (std::size_t q = 0; q < valid.size(); ++q)
          if (!valid[q]) panels.back()[q] = std::nan("");
      }
      return panels;
    };
    const std::vector<std::vector<double>> panels = masked_panels(&RunMeasures::image_omega);
    std::vector<const std::vector<double>*> all;
    for (auto& p : panels) all.push_back(&p);
    const double wmax = robust_range(all, ms.image_bulk[ii], percentile);
    std::vector<std::vector<double>> diffs;
    for (std::size_t r = 1; r < panels.size(); ++r) {
      diffs.emplace_back(panels[0].size());
      for (std::size_t q = 0; q < panels[0].size(); ++q) diffs.back()[q] = panels[r][q] - panels[0][q];
    }
    std::vector<const std::vector<double>*> dall;
    for (auto& d : diffs) dall.push_back(&d);
    const double dmax = robust_range(dall, ms.image_bulk[ii], percentile);

    const std::string csv = "images/vorticity_" + time_tag(t) + ".csv";
    write_slice_csv(out / csv, g, ms.image_bulk[ii], labels, panels);
    json entry = {{"file", csv}, {"kind", "vorticity_slice"}, {"time", t}, {"runs", labels},
                  {"range", {-wmax, wmax}}, {"difference_range", {-dmax, dmax}}, {"percentile", percentile},
                  {"extent", extent}};
    if (g.dim == 3) entry["slice_z"] = slice_z;
    images.push_back(entry);
    const std::string name = "images/vorticity_" + time_tag(t) + ".png";
    std::vector<std::string> titles;
    for (auto& l : labels) titles.push_back(l + "  t = " + number_tag(t));
    write_panels_png(out / name, g.n[0], g.n[1], panels, -wmax, wmax, titles);
    images.push_back({{"file", name}, {"kind", "vorticity_side_by_side"}, {"time", t}, {"runs", labels}, {"range", {-wmax, wmax}}});
    for (std::size_t r = 1; r < panels.size(); ++r) {
      const std::string dn = "images/difference_" + labels[r] + "_" + time_tag(t) + ".png";
      write_panels_png(out / dn, g.n[0], g.n[1], {diffs[r - 1]}, -dmax, dmax, {labels[r] + " - " + labels[0] + "  t = " + number_tag(t)});
      images.push_back({{"file", dn}, {"kind", "vorticity_difference"}, {"time", t}, {"runs", {labels[r], labels[0]}},
                        {"range", {-dmax, dmax}}});
    }
    if (g.dim != 3) continue;
    // |v| and |omega| on the same slice, each on [0, its 99.5th percentile over the bulk].
    for (auto [quantity, member] : {std::pair{"speed", &RunMeasures::image_speed},
                                    std::pair{"vorticity_magnitude", &RunMeasures::image_vorticity_magnitude}}) {
      const auto fields = masked_panels(member);
      std::vector<const std::vector<double>*> fall;
      for (auto& p : fields) fall.push_back(&p);
      const std::string file = std::string("images/") + quantity + "_" + time_tag(t) + ".csv";
      write_slice_csv(out / file, g, ms.image_bulk[ii], labels, fields);
      images.push_back({{"file", file}, {"kind", "field_slice"}, {"quantity", quantity}, {"time", t}, {"runs", labels},
                        {"range", {0.0, robust_range(fall, ms.image_bulk[ii], percentile)}}, {"percentile", percentile},
                        {"extent", extent}, {"slice_z", slice_z}});
    }
  }
  // Q over the whole grid at the last image time, one file per run (report: isosurfaces).
  if (g.dim == 3 && !ms.last_valid.empty()) {
    const double t = tl.times[tl.image_frames.back()];
    for (std::size_t r = 0; r < ms.run.size(); ++r) {
      const RunMeasures& rm = ms.run[r];
      if (rm.last_q.empty()) continue;
      const std::string file = "images/q_" + labels[r] + "_" + time_tag(t) + ".vti";
      write_volume_vti(out / file, g, {{"q", rm.last_q}, {"valid", ms.last_valid}});
      images.push_back({{"file", file}, {"kind", "q_field"}, {"time", t}, {"run", labels[r]},
                        {"threshold", json_number(rm.last_q_threshold)},
                        {"threshold_rule", "Q > q_threshold <|Omega|^2> over the whole region (compare/vortex_statistics.md)"}});
    }
  }
  return images;
}

// ---------------------------------------------------------------- stage 6: outputs

void write_outputs(const json& doc, const Inputs& in, const Timeline& tl, const Measured& ms, std::vector<SpectrumRow> spectrum_rows,
                   int pdf_bins, const fs::path& out) {
  std::vector<SeriesRow> series_rows;
  std::vector<PdfRow> pdf_rows;
  // Components on [-m, m], the magnitude on [0, mm]; one histogram per signal from the
  // sample sets it pools (3D "vorticity": the three components).
  const double m = ms.pdf_max > 0 ? ms.pdf_max : 1.0, mm = ms.pdf_magnitude_max > 0 ? ms.pdf_magnitude_max : 1.0;
  auto pdf_of = [&](std::vector<const std::vector<float>*> sets, bool magnitude, const std::string& signal,
                    const std::string& label, Region g, std::optional<double> time) {
    const double lo = magnitude ? 0.0 : -m, width = (magnitude ? mm : 2 * m) / pdf_bins;
    std::vector<double> h(pdf_bins, 0.0);
    std::size_t count = 0;
    for (auto* samples : sets) {
      for (float w : *samples) h[std::clamp(int((w - lo) / width), 0, pdf_bins - 1)] += 1;
      count += samples->size();
    }
    for (int b = 0; b < pdf_bins; ++b)
      pdf_rows.push_back({label, region_name(g), time ? "frame" : "pooled", signal, time, lo + (b + 0.5) * width,
                          count == 0 ? 0.0 : h[b] / (count * width)});
  };
  for (std::size_t r = 0; r < in.runs.size(); ++r) {
    const std::string& label = in.runs[r]->label;
    const RunMeasures& rm = ms.run[r];
    for (Region g : all_regions)
      for (std::size_t i = 0; i < tl.times.size(); ++i) {
        SeriesRow row{label, region_name(g), tl.times[i], {}};
        for (auto& k : frame_keys) {
          const double v = rm.series[std::size_t(g)].at(k)[i];
          row.values.push_back(std::isfinite(v) ? std::optional(v) : std::nullopt);
        }
        series_rows.push_back(row);
      }
    spectrum_rows.insert(spectrum_rows.end(), rm.spectrum_rows.begin(), rm.spectrum_rows.end());
    for (auto& [key, s] : rm.spectrum_sum)
      for (std::size_t i = 0; i < s.k.size(); ++i)
        spectrum_rows.push_back({label, region_name(std::get<2>(key)), std::get<0>(key) + "_mean", std::get<1>(key), std::nullopt,
                                 s.k[i], s.E[i] / std::max(rm.averaged, 1)});
    for (Region g : all_regions)
      for (bool pooled : {true, false}) {
        const auto& sets = (pooled ? rm.pdf_pooled : rm.pdf_last)[std::size_t(g)];
        const std::optional<double> time = pooled ? std::nullopt : std::optional(tl.times.back());
        if (in.grid.dim == 2) {
          pdf_of({&sets[0]}, false, "vorticity", label, g, time);
          continue;
        }
        pdf_of({&sets[0], &sets[1], &sets[2]}, false, "vorticity", label, g, time);
        for (int c = 0; c < 3; ++c) pdf_of({&sets[c]}, false, std::string("vorticity_") + "xyz"[c], label, g, time);
        pdf_of({&sets[3]}, true, "vorticity_magnitude", label, g, time);
      }
  }
  write_json_file(doc, out / "metrics.json");
  write_series_csv(out / "series.csv", frame_keys, series_rows);
  write_spectra_csv(out / "spectra.csv", spectrum_rows);
  write_pdf_csv(out / "pdf.csv", pdf_rows);
}

}  // namespace

void run_compare(const CompareOptions& opt) {
  json provenance = provenance_block();
  Inputs in = open_inputs(opt);
  std::vector<std::vector<double>> run_times;
  for (auto& r : in.runs) run_times.push_back(r->times);
  const Timeline tl = comparison_times(run_times, in.cs.time.output_interval, in.cs.compare.average_from);
  const Measured ms = measure_runs(in, tl, opt);

  // metrics.json: the runs' summaries, ratios, budgets, benchmarks.
  fs::create_directories(opt.out / "images");
  const auto& cs = in.cs;
  const SampleGrid& grid = in.grid;
  json doc;
  doc["schema"] = metrics_schema;
  doc["schema_version"] = metrics_schema_version;
  doc["case"] = {{"name", cs.name}, {"file", in.case_source}, {"dim", cs.domain.dim}};
  doc["provenance"] = provenance;
  json size = json::array();
  for (int a = 0; a < 3; ++a) size.push_back(a < grid.dim ? grid.length(a) : 0.0);
  doc["grid"] = {{"dim", grid.dim}, {"cells", grid.n}, {"origin", grid.origin}, {"spacing", grid.h}, {"size", size},
                 {"periodic", grid.periodic}, {"points", grid.size()}, {"fluid_points", ms.fluid_points},
                 {"bulk_points", ms.bulk_points}, {"band_points", ms.band_points}};
  double Lmax = 0;
  for (int a = 0; a < grid.dim; ++a) Lmax = std::max(Lmax, grid.length(a));
  const double k_nyquist = std::numbers::pi / grid.h, m = ms.pdf_max > 0 ? ms.pdf_max : 1.0;
  doc["settings"] = {{"high_k_fraction", cs.compare.high_k_fraction}, {"k_nyquist", k_nyquist},
                     {"k_cut", cs.compare.high_k_fraction * k_nyquist}, {"shell_width", 2 * std::numbers::pi / Lmax},
                     {"average_from", cs.compare.average_from}, {"wall_band", cs.compare.wall_band},
                     {"mask_taper", cs.compare.mask_taper},
                     {"window", cs.compare.window.empty() ? json(nullptr) : json(cs.compare.window)},
                     {"pdf_range", {-m, m}},
                     {"pdf_magnitude_range", grid.dim == 3 ? json{0.0, ms.pdf_magnitude_max > 0 ? ms.pdf_magnitude_max : 1.0} : json(nullptr)},
                     {"pdf_bins", opt.pdf_bins}, {"vortex_min_area", opt.vortex_min_area},
                     {"q_threshold", grid.dim == 3 ? json(cs.compare.q_threshold) : json(nullptr)},
                     {"pdf_sample_stride", ms.pdf_stride}, {"times", tl.times}};
  Flat flat;
  std::vector<SpectrumRow> spectrum_rows;
  std::vector<std::string> labels;
  for (auto& r : in.runs) labels.push_back(r->label);
  json run_docs = json::array();
  for (std::size_t r = 0; r < in.runs.size(); ++r) {
    json rd = run_document(in, tl, ms, r, flat, spectrum_rows);
    if (r == 0) {
      rd["added_turbulence"] = nullptr;
      doc["reference"] = rd;
    } else {
      run_docs.push_back(rd);
    }
  }
  added_turbulence(ms, labels, run_docs, flat, tl);
  doc["runs"] = run_docs;
  doc["benchmark_checks"] = benchmark_checks(cs, doc, labels);
  doc["images"] = write_images(in, tl, ms, opt.out);
  doc["metrics"] = flat.map;
  finish_provenance(doc["provenance"]);

  write_outputs(doc, in, tl, ms, std::move(spectrum_rows), opt.pdf_bins, opt.out);
  if (opt.progress)
    *opt.progress << "[compare] wrote " << (opt.out / "metrics.json").string() << ", series.csv, spectra.csv, pdf.csv, "
                  << doc["images"].size() << " images" << std::endl;
}

}  // namespace mpapic::compare

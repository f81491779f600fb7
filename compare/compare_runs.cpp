#include "compare/compare_runs.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <map>
#include <memory>
#include <numbers>
#include <set>

#include <nlohmann/json.hpp>
#include <vtkUnstructuredGrid.h>

#include "compare/benchmarks.hpp"
#include "compare/field_images.hpp"
#include "compare/resample.hpp"
#include "compare/sampled_field.hpp"
#include "compare/spectra.hpp"
#include "compare/vorticity.hpp"
#include "data_formats/case_file.hpp"
#include "data_formats/foam_vtk.hpp"
#include "data_formats/grid_frame.hpp"
#include "data_formats/json_file.hpp"
#include "data_formats/metrics.hpp"
#include "data_formats/time_series_csv.hpp"
#include "mpapic_version.hpp"

namespace mpapic::compare {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json read_run_json(const fs::path& dir) {
  fs::path f = dir / "run.json";
  if (!fs::exists(f)) return nullptr;
  try {
    return read_json_file(f);
  } catch (const std::exception& e) {
    throw InputError(e.what());
  }
}

// The case a run recorded in its run.json: "case_toml" (the resolved case, overrides
// applied: what the solver wrote), else a path in "case_file" / "case" with "overrides".
struct RecordedCase {
  Case c;
  std::string source;
};
std::vector<std::string> recorded_overrides(const json& rj);
std::optional<RecordedCase> recorded_case(const json& rj, const fs::path& dir) {
  if (!rj.is_object()) return std::nullopt;
  std::string where = (dir / "run.json").string();
  try {
    if (rj.contains("case_toml") && rj["case_toml"].is_string())
      return RecordedCase{parse_case(rj["case_toml"].get<std::string>(), where + ": case_toml"), where + " (case_toml)"};
    for (auto key : {"case_file", "case"})
      if (rj.contains(key) && rj[key].is_string()) {
        fs::path p = rj[key].get<std::string>();
        if (p.is_relative() && !fs::exists(p)) p = dir / p;
        if (fs::exists(p) && fs::is_regular_file(p)) return RecordedCase{load_case(p, recorded_overrides(rj)), fs::absolute(p).string()};
      }
  } catch (const CaseError& e) {
    throw InputError(where + ": the recorded case does not load: " + e.what());
  }
  return std::nullopt;
}

std::vector<std::string> recorded_overrides(const json& rj) {
  std::vector<std::string> out;
  const json* o = nullptr;
  if (rj.is_object() && rj.contains("overrides")) o = &rj["overrides"];
  else if (rj.is_object() && rj.contains("case") && rj["case"].is_object() && rj["case"].contains("overrides")) o = &rj["case"]["overrides"];
  if (o && o->is_array())
    for (auto& s : *o)
      if (s.is_string()) out.push_back(s.get<std::string>());
  return out;
}

// One run's frames, each loaded on demand and sampled onto the comparison grid.
class RunSeries {
 public:
  virtual ~RunSeries() = default;
  std::string label, solver;
  fs::path dir;
  json run_json;
  std::vector<double> times;
  virtual SampledFrame load(std::size_t i) = 0;

  // The frame at time t: an output time, or linear interpolation between the two around it.
  SampledFrame at(double t, double eps) {
    auto it = std::lower_bound(times.begin(), times.end(), t - eps);
    std::size_t i = it - times.begin();
    if (i < times.size() && std::abs(times[i] - t) <= eps) return cached(i);
    if (i == 0 || i >= times.size()) throw InputError(dir.string() + ": no frame around t = " + std::to_string(t));
    SampledFrame f = interpolate_in_time(cached(i - 1), cached(i), t);
    return f;
  }

 private:
  std::map<std::size_t, SampledFrame> cache_;
  const SampledFrame& cached(std::size_t i) {
    auto it = cache_.find(i);
    if (it != cache_.end()) return it->second;
    while (cache_.size() >= 2) cache_.erase(cache_.begin());  // frames are visited in time order
    return cache_.emplace(i, load(i)).first->second;
  }
};

// The APIC solver's output: fields.pvd + fields_NNNNN.vti on the case grid itself.
class GridSeries : public RunSeries {
 public:
  GridSeries(const fs::path& d, const SampleGrid& g) : grid_(g) {
    dir = d;
    solver = "apic";
    pvd_ = d / "fields.pvd";
    try {
      entries_ = read_pvd(pvd_);
    } catch (const std::exception& e) {
      throw InputError(e.what());
    }
    std::sort(entries_.begin(), entries_.end(), [](auto& a, auto& b) { return a.time < b.time; });
    for (auto& e : entries_) times.push_back(e.time);
  }
  SampledFrame load(std::size_t i) override {
    fs::path f = pvd_.parent_path() / entries_[i].file;
    GridFrame gf;
    try {
      gf = read_vti(f);
    } catch (const std::exception& e) {
      throw InputError(e.what());
    }
    for (int a = 0; a < 3; ++a)
      if (gf.cells[a] != grid_.n[a] || std::abs(gf.origin[a] - grid_.origin[a]) > 1e-6 * grid_.h ||
          (a < grid_.dim && std::abs(gf.spacing[a] - grid_.h) > 1e-9 * grid_.h))
        throw InputError(f.string() + ": grid (" + std::to_string(gf.cells[0]) + " x " + std::to_string(gf.cells[1]) + " x " +
                         std::to_string(gf.cells[2]) + " points) does not match the case grid's cell centres");
    const FieldArray* v = gf.find("velocity");
    if (!v || v->components != 3) throw InputError(f.string() + ": no 3-component point array 'velocity'");
    SampledFrame s;
    s.time = entries_[i].time;
    s.velocity = v->values;
    if (const FieldArray* m = gf.find("microrotation")) {
      if (m->components == 3) s.microrotation = m->values;
      else if (m->components == 1) {  // a 2D scalar w: the z component
        s.microrotation.assign(3 * gf.point_count(), 0.0);
        for (std::size_t p = 0; p < gf.point_count(); ++p) s.microrotation[3 * p + 2] = m->values[p];
      }
    }
    s.valid.assign(gf.point_count(), 1);
    if (const FieldArray* solid = gf.find("solid"))
      for (std::size_t p = 0; p < gf.point_count(); ++p)
        if (solid->values[p * solid->components] != 0) s.valid[p] = 0;
    for (std::size_t p = 0; p < gf.point_count(); ++p)
      for (int c = 0; c < 3; ++c)
        if (!std::isfinite(s.velocity[3 * p + c])) s.valid[p] = 0;
    return s;
  }

 private:
  SampleGrid grid_;
  fs::path pvd_;
  std::vector<PvdEntry> entries_;
};

// OpenFOAM through foamToVTK: cell data resampled onto the grid.
class FoamSeries : public RunSeries {
 public:
  FoamSeries(const fs::path& d, const SampleGrid& g) : grid_(g) {
    dir = d;
    solver = "openfoam";
    try {
      entries_ = list_foam_series(d);
    } catch (const std::exception& e) {
      throw InputError(e.what());
    }
    for (auto& e : entries_) times.push_back(e.time);
  }
  SampledFrame load(std::size_t i) override {
    const fs::path& f = entries_[i].file;
    vtkSmartPointer<vtkUnstructuredGrid> mesh;
    try {
      mesh = read_foam_internal(f);
    } catch (const std::exception& e) {
      throw InputError(e.what());
    }
    if (!resampler_ || !resampler_->same_mesh(mesh)) resampler_ = std::make_unique<CellResampler>(mesh, grid_);
    SampledFrame s;
    s.time = entries_[i].time;
    int nc = 0;
    try {
      s.velocity = resampler_->sample(mesh, "U", nc);
    } catch (const std::exception& e) {
      throw InputError(f.string() + ": " + e.what());
    }
    if (nc != 3) throw InputError(f.string() + ": cell array 'U' has " + std::to_string(nc) + " components, expected 3");
    s.valid = resampler_->inside();
    return s;
  }

 private:
  SampleGrid grid_;
  std::vector<FoamSeriesEntry> entries_;
  std::unique_ptr<CellResampler> resampler_;
};

std::unique_ptr<RunSeries> open_run(const fs::path& dir, const SampleGrid& g) {
  if (!fs::is_directory(dir)) throw InputError(dir.string() + ": no such run directory");
  if (fs::exists(dir / "fields.pvd")) return std::make_unique<GridSeries>(dir, g);
  bool foam = fs::is_directory(dir / "VTK");
  for (auto& e : fs::directory_iterator(dir))
    if (e.path().string().ends_with(".vtm.series") || e.path().string().ends_with(".vtk.series")) foam = true;
  if (foam) return std::make_unique<FoamSeries>(dir, g);
  throw InputError(dir.string() + ": neither fields.pvd (an APIC run) nor a foamToVTK VTK/ directory (an OpenFOAM run)");
}

// Everything measured for one run.
struct RunResult {
  std::vector<json> frames;
  std::map<std::string, std::vector<double>> frame_values;  // metric -> per comparison time (NaN: null)
  std::map<std::string, Spectrum> spectrum_sum;             // kind -> sum over averaged frames
  int averaged = 0;
  std::vector<float> pdf_samples, pdf_last;
  std::vector<SpectrumRow> spectrum_rows;
};

const std::vector<std::string> frame_keys = {
    "kinetic_energy", "enstrophy", "vorticity_rms", "vorticity_mean", "vorticity_skewness", "vorticity_flatness",
    "microrotation_energy", "vortex_count", "high_k_energy", "error_velocity_l2", "error_velocity_max",
    "error_vorticity_l2", "error_vorticity_max", "error_velocity_l2_rel", "error_vorticity_l2_rel"};

std::string iso_time_now() {
  std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

std::string hostname() {
  char buf[256] = {0};
  gethostname(buf, sizeof buf - 1);
  return buf;
}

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

void add_spectrum(std::map<std::string, Spectrum>& sum, const std::string& kind, const Spectrum& s) {
  auto it = sum.find(kind);
  if (it == sum.end()) {
    sum[kind] = s;
    return;
  }
  if (it->second.E.size() < s.E.size()) it->second.E.resize(s.E.size(), 0.0), it->second.k = s.k;
  for (std::size_t i = 0; i < s.E.size(); ++i) it->second.E[i] += s.E[i];
}

json parameters_of(const Case& c, const std::string& solver, const std::vector<std::string>& overrides) {
  json p;
  p["nu"] = c.fluid.nu;
  if (solver == "openfoam") {
    p["solver"] = c.openfoam.solver;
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

}  // namespace

void run_compare(const CompareOptions& opt) {
  auto say = [&](const std::string& s) {
    if (opt.progress) *opt.progress << s << std::endl;
  };
  // --- runs and the case ---
  std::vector<fs::path> dirs = {opt.reference};
  dirs.insert(dirs.end(), opt.tests.begin(), opt.tests.end());
  if (opt.tests.empty()) throw InputError("compare: at least one --test run is needed");
  std::vector<json> run_jsons;
  for (auto& d : dirs) {
    if (!fs::is_directory(d)) throw InputError(d.string() + ": no such run directory");
    run_jsons.push_back(read_run_json(d));
  }
  std::vector<std::optional<RecordedCase>> recorded;
  for (std::size_t r = 0; r < dirs.size(); ++r) recorded.push_back(recorded_case(run_jsons[r], dirs[r]));
  Case cs;
  std::string case_source;
  if (opt.case_file) {
    if (!fs::exists(*opt.case_file)) throw InputError(opt.case_file->string() + ": no such case file");
    cs = load_case(*opt.case_file, opt.overrides);  // CaseError propagates (exit 2)
    case_source = fs::absolute(*opt.case_file).lexically_normal().string();
  } else {
    for (auto& rc : recorded)
      if (rc) {
        cs = rc->c;
        case_source = rc->source;
        break;
      }
    if (case_source.empty()) throw InputError("compare: no --case given and no run.json records its case");
    if (!opt.overrides.empty()) throw InputError("compare: --set needs --case");
  }
  SampleGrid grid = sample_grid(cs.domain);
  std::vector<std::uint8_t> case_mask = case_fluid_mask(cs);
  const double fluid_volume = double(std::count(case_mask.begin(), case_mask.end(), 1)) * std::pow(grid.h, grid.dim);

  std::vector<std::unique_ptr<RunSeries>> runs;
  std::set<std::string> labels;
  for (std::size_t r = 0; r < dirs.size(); ++r) {
    auto run = open_run(dirs[r], grid);
    run->run_json = run_jsons[r];
    std::string base = fs::absolute(dirs[r]).lexically_normal().filename().string();
    if (base.empty()) base = fs::absolute(dirs[r]).lexically_normal().parent_path().filename().string();
    std::string label = base;
    for (int n = 2; labels.count(label); ++n) label = base + "_" + std::to_string(n);
    labels.insert(label);
    run->label = label;
    if (run->times.empty()) throw InputError(dirs[r].string() + ": the run has no frames");
    runs.push_back(std::move(run));
  }

  // --- comparison times: the reference's, inside every test run's span ---
  double eps = 1e-9 * std::max(cs.time.output_interval, 1e-12) + 1e-12;
  std::vector<double> times;
  for (double t : runs[0]->times) {
    bool ok = true;
    for (std::size_t r = 1; r < runs.size(); ++r)
      ok = ok && t >= runs[r]->times.front() - eps && t <= runs[r]->times.back() + eps;
    if (ok) times.push_back(t);
  }
  if (times.empty()) throw InputError("compare: the reference's output times do not overlap every test run's");
  std::vector<bool> averaged(times.size());
  bool any = false;
  for (std::size_t i = 0; i < times.size(); ++i) {
    averaged[i] = times[i] >= cs.compare.average_from - eps;
    any = any || averaged[i];
  }
  if (!any) std::fill(averaged.begin(), averaged.end(), true);
  // Time averages (and force / probe statistics) start here: average_from, or the first
  // comparison time when no frame reaches it.
  const double average_start = times[std::find(averaged.begin(), averaged.end(), true) - averaged.begin()];
  std::set<std::size_t> image_frames = {times.size() - 1};
  for (std::size_t i = 0; i < times.size(); ++i)
    if (averaged[i]) {
      image_frames.insert(i);
      break;
    }

  // --- spectral machinery: plans made once ---
  std::array<bool, 3> taper{};
  for (int a = 0; a < grid.dim; ++a) taper[a] = !grid.periodic[a];
  SpectralAnalyzer full(grid, taper);
  std::optional<GridWindow> window;
  std::unique_ptr<SpectralAnalyzer> windowed;
  if (!cs.compare.window.empty()) {
    window = grid_window(grid, cs.compare.window);
    windowed = std::make_unique<SpectralAnalyzer>(window->grid, std::array<bool, 3>{true, true, grid.dim == 3});
  }
  const double k_nyquist = std::numbers::pi / grid.h;
  const double k_cut = cs.compare.high_k_fraction * k_nyquist;
  int n_avg = int(std::count(averaged.begin(), averaged.end(), true));
  std::size_t per_frame_samples = (grid.dim == 2 ? 1 : 3) * grid.size();
  std::size_t pdf_stride = std::max<std::size_t>(1, (per_frame_samples * n_avg + 16000000 - 1) / 16000000);

  std::vector<RunResult> res(runs.size());
  std::vector<std::vector<std::vector<double>>> image_omega(runs.size());  // [run][image index] omega_z slice
  std::vector<std::vector<std::uint8_t>> image_mask;
  std::vector<double> image_times;
  std::size_t fluid_points = 0;
  double pdf_max = 0;

  for (std::size_t fi = 0; fi < times.size(); ++fi) {
    const double t = times[fi];
    std::vector<SampledFrame> fr;
    for (auto& run : runs) fr.push_back(run->at(t, eps));
    std::vector<std::uint8_t> mask = case_mask;
    for (auto& f : fr)
      for (std::size_t p = 0; p < mask.size(); ++p) mask[p] = mask[p] && f.valid[p];
    std::size_t nvalid = std::count(mask.begin(), mask.end(), 1);
    fluid_points = nvalid;
    if (nvalid == 0) throw InputError("compare: every grid point is masked at t = " + std::to_string(t));

    std::vector<std::vector<double>> omegas(runs.size());
    char head[96];
    std::snprintf(head, sizeof head, "[compare] frame %zu/%zu t = %.6g", fi + 1, times.size(), t);
    std::string line = head;
    for (std::size_t r = 0; r < runs.size(); ++r) {
      auto grad = velocity_gradient(grid, fr[r].velocity, mask);
      omegas[r] = vorticity(grad);
      auto ind = vortex_indicator(grid, grad);
      FieldStatistics st = field_statistics(grid, fr[r].velocity, omegas[r], ind, fr[r].microrotation, cs.micropolar.theta, mask,
                                            opt.vortex_min_area);
      Spectrum shell = full.shell(fr[r].velocity, mask);
      json fj;
      fj["time"] = t;
      fj["kinetic_energy"] = st.kinetic_energy;
      fj["enstrophy"] = st.enstrophy;
      fj["vorticity_rms"] = st.vorticity_rms;
      fj["vorticity_mean"] = st.vorticity_mean;
      fj["vorticity_skewness"] = st.vorticity_skewness;
      fj["vorticity_flatness"] = st.vorticity_flatness;
      fj["microrotation_energy"] = json_number(st.microrotation_energy);
      fj["vortex_count"] = st.vortex_count;
      fj["high_k_energy"] = shell.above(k_cut);
      for (auto k : {"error_velocity_l2", "error_velocity_max", "error_vorticity_l2", "error_vorticity_max", "error_velocity_l2_rel",
                     "error_vorticity_l2_rel"})
        fj[k] = nullptr;
      if (r > 0) {
        double ev = 0, evm = 0, ew = 0, ewm = 0, rv = 0, rw = 0;
        for (std::size_t p = 0; p < mask.size(); ++p) {
          if (!mask[p]) continue;
          double dv = 0, dw = 0;
          for (int c = 0; c < 3; ++c) {
            double a = fr[r].velocity[3 * p + c] - fr[0].velocity[3 * p + c];
            double b = omegas[r][3 * p + c] - omegas[0][3 * p + c];
            dv += a * a, dw += b * b;
            rv += fr[0].velocity[3 * p + c] * fr[0].velocity[3 * p + c];
            rw += omegas[0][3 * p + c] * omegas[0][3 * p + c];
          }
          ev += dv, ew += dw, evm = std::max(evm, std::sqrt(dv)), ewm = std::max(ewm, std::sqrt(dw));
        }
        fj["error_velocity_l2"] = std::sqrt(ev / nvalid);
        fj["error_velocity_max"] = evm;
        fj["error_vorticity_l2"] = std::sqrt(ew / nvalid);
        fj["error_vorticity_max"] = ewm;
        fj["error_velocity_l2_rel"] = json_number(rv > 0 ? std::optional(std::sqrt(ev / rv)) : std::nullopt);
        fj["error_vorticity_l2_rel"] = json_number(rw > 0 ? std::optional(std::sqrt(ew / rw)) : std::nullopt);
      }
      for (auto& k : frame_keys) res[r].frame_values[k].push_back(fj[k].is_number() ? fj[k].get<double>() : std::nan(""));
      res[r].frames.push_back(fj);

      // Spectra: per frame rows, sums for the time average.
      std::vector<std::pair<std::string, Spectrum>> spectra = {{"shell", shell}};
      for (int a = 0; a < grid.dim; ++a)
        if (grid.periodic[a]) spectra.push_back({std::string(1, "xyz"[a]), full.line(fr[r].velocity, mask, a)});
      if (windowed) {
        std::vector<double> wv;
        std::vector<std::uint8_t> wm;
        crop(grid, *window, fr[r].velocity, mask, wv, wm);
        if (std::count(wm.begin(), wm.end(), 1) > 0) spectra.push_back({"window", windowed->shell(wv, wm)});
      }
      for (auto& [kind, s] : spectra) {
        for (std::size_t i = 0; i < s.k.size(); ++i) res[r].spectrum_rows.push_back({runs[r]->label, kind, "velocity", t, s.k[i], s.E[i]});
        if (averaged[fi]) add_spectrum(res[r].spectrum_sum, kind, s);
      }
      // PDF samples.
      std::size_t counter = 0;
      bool last = fi + 1 == times.size();
      if (last) res[r].pdf_last.clear();
      for_each_vorticity_sample(grid, omegas[r], mask, [&](double w) {
        pdf_max = std::max(pdf_max, std::abs(w));
        if (averaged[fi] && counter % pdf_stride == 0) res[r].pdf_samples.push_back(float(w));
        if (last) res[r].pdf_last.push_back(float(w));
        ++counter;
      });
      if (averaged[fi]) ++res[r].averaged;
      char buf[160];
      std::snprintf(buf, sizeof buf, "  %s: KE %.4g, enstrophy %.4g, vortices %d", runs[r]->label.c_str(), st.kinetic_energy,
                    st.enstrophy, st.vortex_count);
      line += buf;
    }
    say(line);
    if (image_frames.count(fi)) {
      image_times.push_back(t);
      int kz = grid.n[2] / 2;
      std::vector<std::uint8_t> sm(std::size_t(grid.n[0]) * grid.n[1]);
      for (std::size_t r = 0; r < runs.size(); ++r) {
        std::vector<double> slice(sm.size());
        for (int j = 0; j < grid.n[1]; ++j)
          for (int i = 0; i < grid.n[0]; ++i) {
            std::size_t p = grid.index(i, j, kz), q = std::size_t(j) * grid.n[0] + i;
            sm[q] = mask[p];
            slice[q] = mask[p] ? omegas[r][3 * p + 2] : std::nan("");
          }
        image_omega[r].push_back(slice);
      }
      image_mask.push_back(sm);
    }
  }

  // --- assemble metrics.json ---
  fs::create_directories(opt.out / "images");
  json doc;
  doc["schema"] = metrics_schema;
  doc["schema_version"] = metrics_schema_version;
  doc["case"] = {{"name", cs.name}, {"file", case_source}, {"dim", cs.domain.dim}};
  doc["provenance"] = {{"version", mpapic::version}, {"git_revision", mpapic::git_revision}, {"time", iso_time_now()},
                       {"host", hostname()}, {"command", opt.command_line}};
  json size = json::array();
  for (int a = 0; a < 3; ++a) size.push_back(a < grid.dim ? grid.length(a) : 0.0);
  doc["grid"] = {{"dim", grid.dim}, {"cells", grid.n}, {"origin", grid.origin}, {"spacing", grid.h}, {"size", size},
                 {"periodic", grid.periodic}, {"points", grid.size()}, {"fluid_points", fluid_points}};
  double Lmax = 0;
  for (int a = 0; a < grid.dim; ++a) Lmax = std::max(Lmax, grid.length(a));
  double m = pdf_max > 0 ? pdf_max : 1.0;
  doc["settings"] = {{"high_k_fraction", cs.compare.high_k_fraction}, {"k_nyquist", k_nyquist}, {"k_cut", k_cut},
                     {"shell_width", 2 * std::numbers::pi / Lmax}, {"average_from", cs.compare.average_from},
                     {"window", cs.compare.window.empty() ? json(nullptr) : json(cs.compare.window)},
                     {"pdf_range", {-m, m}}, {"pdf_bins", opt.pdf_bins}, {"vortex_min_area", opt.vortex_min_area},
                     {"pdf_sample_stride", pdf_stride}, {"times", times}};

  json flat = json::object();
  auto put = [&](const std::string& label, const std::string& key, const json& v) {
    if (v.is_number()) flat[label + "." + key] = v;
  };
  std::vector<SpectrumRow> spectrum_rows;
  std::vector<PdfRow> pdf_rows;
  std::vector<SeriesRow> series_rows;
  json summaries = json::array();
  json run_docs = json::array();
  const double width = 2 * m / opt.pdf_bins;
  auto pdf_of = [&](const std::vector<float>& samples, const std::string& label, std::optional<double> time) {
    std::vector<double> h(opt.pdf_bins, 0.0);
    for (float w : samples) h[std::clamp(int((w + m) / width), 0, opt.pdf_bins - 1)] += 1;
    for (int b = 0; b < opt.pdf_bins; ++b)
      pdf_rows.push_back({label, time, -m + (b + 0.5) * width, samples.empty() ? 0.0 : h[b] / (samples.size() * width)});
  };

  for (std::size_t r = 0; r < runs.size(); ++r) {
    const auto& run = *runs[r];
    RunResult& rr = res[r];
    json rd;
    rd["label"] = run.label;
    rd["role"] = r == 0 ? "reference" : "test";
    rd["solver"] = run.solver;
    rd["path"] = fs::absolute(run.dir).lexically_normal().string();
    rd["frames_read"] = run.times.size();
    // Parameters: the case as this run ran it (its recorded case and overrides when known).
    std::vector<std::string> ov = recorded_overrides(run.run_json);
    rd["parameters"] = parameters_of(recorded[r] ? recorded[r]->c : cs, run.solver, ov);
    rd["frames"] = rr.frames;
    json summary;
    for (auto& k : frame_keys) {
      double s = 0;
      int n = 0;
      for (std::size_t i = 0; i < times.size(); ++i)
        if (averaged[i] && std::isfinite(rr.frame_values[k][i])) s += rr.frame_values[k][i], ++n;
      summary[k] = n ? json(s / n) : json(nullptr);
      put(run.label, k, summary[k]);
    }
    double from = times.front(), to = times.back();
    for (std::size_t i = 0; i < times.size(); ++i)
      if (averaged[i]) {
        from = times[i];
        break;
      }
    summary["from"] = from;
    summary["to"] = to;
    summary["frames_averaged"] = rr.averaged;
    rd["summary"] = summary;
    put(run.label, "final_kinetic_energy", rr.frames.back()["kinetic_energy"]);
    put(run.label, "final_enstrophy", rr.frames.back()["enstrophy"]);
    summaries.push_back(summary);
    if (r == 0) {
      rd["added_turbulence"] = nullptr;
    } else {
      json at;
      const json& ref = summaries[0];
      for (auto k : {"high_k_energy", "enstrophy", "vortex_count"}) {
        bool ok = ref[k].is_number() && summary[k].is_number() && ref[k].get<double>() != 0;
        at[k] = ok ? json(summary[k].get<double>() / ref[k].get<double>()) : json(nullptr);
        put(run.label, std::string("ratio_") + k, at[k]);
      }
      rd["added_turbulence"] = at;
    }
    json budget = run.solver == "apic" ? energy_budget_from_run_json(run.run_json, fluid_volume) : json(nullptr);
    rd["energy_budget"] = budget;
    if (budget.is_object()) {
      put(run.label, "energy_injected_predicted", budget["injected_predicted"]);
      put(run.label, "energy_exchange_change_measured", budget["exchange_change_measured"]);
      put(run.label, "energy_total_change_measured", budget["total_change_measured"]);
    }
    json bench = benchmark_of(run.dir, cs, average_start - eps, run.label, spectrum_rows);
    rd["benchmark"] = bench;
    if (bench.is_object())
      for (auto k : {"cd_mean", "cd_max", "cl_max", "cl_amplitude", "strouhal"}) put(run.label, k, bench[k]);
    rd["probes"] = probes_of(run.dir, cs, average_start - eps, run.label, spectrum_rows);
    if (r == 0)
      doc["reference"] = rd;
    else
      run_docs.push_back(rd);

    // CSV rows.
    for (std::size_t i = 0; i < times.size(); ++i) {
      SeriesRow row{run.label, times[i], {}};
      for (auto& k : frame_keys) {
        double v = rr.frame_values[k][i];
        row.values.push_back(std::isfinite(v) ? std::optional(v) : std::nullopt);
      }
      series_rows.push_back(row);
    }
    spectrum_rows.insert(spectrum_rows.end(), rr.spectrum_rows.begin(), rr.spectrum_rows.end());
    for (auto& [kind, s] : rr.spectrum_sum)
      for (std::size_t i = 0; i < s.k.size(); ++i)
        spectrum_rows.push_back({run.label, kind, "velocity", std::nullopt, s.k[i], s.E[i] / std::max(rr.averaged, 1)});
    pdf_of(rr.pdf_samples, run.label, std::nullopt);
    pdf_of(rr.pdf_last, run.label, times.back());
  }
  doc["runs"] = run_docs;

  // Benchmark checks against the case's published intervals.
  json checks = json::array();
  for (auto& [q, iv] : cs.benchmark) {
    for (std::size_t r = 0; r < runs.size(); ++r) {
      const json& b = r == 0 ? doc["reference"]["benchmark"] : doc["runs"][r - 1]["benchmark"];
      if (!b.is_object() || !b.contains(q) || !b[q].is_number()) continue;
      double v = b[q].get<double>();
      checks.push_back({{"quantity", q}, {"run", runs[r]->label}, {"value", v}, {"low", iv.first}, {"high", iv.second},
                        {"pass", v >= iv.first && v <= iv.second}});
    }
  }
  doc["benchmark_checks"] = checks;

  // Images: vorticity side by side on one scale, differences on their own.
  json images = json::array();
  std::vector<std::string> labels_in_order;
  for (auto& run : runs) labels_in_order.push_back(run->label);
  for (std::size_t ii = 0; ii < image_times.size(); ++ii) {
    double t = image_times[ii];
    double wmax = 0;
    for (auto& per_run : image_omega)
      for (double w : per_run[ii])
        if (std::isfinite(w)) wmax = std::max(wmax, std::abs(w));
    if (wmax == 0) wmax = 1;
    std::vector<std::vector<double>> panels;
    for (auto& per_run : image_omega) panels.push_back(per_run[ii]);
    std::string name = "images/vorticity_" + time_tag(t) + ".png";
    std::vector<std::string> titles;
    for (auto& l : labels_in_order) titles.push_back(l + "  t = " + number_tag(t));
    write_panels_png(opt.out / name, grid.n[0], grid.n[1], panels, -wmax, wmax, titles);
    images.push_back({{"file", name}, {"kind", "vorticity_side_by_side"}, {"time", t}, {"runs", labels_in_order}, {"range", {-wmax, wmax}}});
    char legend[128];
    std::snprintf(legend, sizeof legend, "images/legend_vorticity_%s_%.4g_%.4g.png", time_tag(t).c_str(), -wmax, wmax);
    std::vector<std::vector<double>> ramp(1, std::vector<double>(256 * 8));
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 256; ++i) ramp[0][j * 256 + i] = -wmax + 2 * wmax * (i + 0.5) / 256;
    write_panels_png(opt.out / legend, 256, 8, ramp, -wmax, wmax);
    images.push_back({{"file", legend}, {"kind", "legend"}, {"time", t}, {"runs", labels_in_order}, {"range", {-wmax, wmax}}});
    for (std::size_t r = 1; r < runs.size(); ++r) {
      std::vector<double> d(panels[0].size());
      double dmax = 0;
      for (std::size_t q = 0; q < d.size(); ++q) {
        d[q] = panels[r][q] - panels[0][q];
        if (std::isfinite(d[q])) dmax = std::max(dmax, std::abs(d[q]));
      }
      if (dmax == 0) dmax = 1;
      std::string dn = "images/difference_" + runs[r]->label + "_" + time_tag(t) + ".png";
      write_panels_png(opt.out / dn, grid.n[0], grid.n[1], {d}, -dmax, dmax, {runs[r]->label + " - " + runs[0]->label});
      images.push_back({{"file", dn}, {"kind", "vorticity_difference"}, {"time", t}, {"runs", {runs[r]->label, runs[0]->label}},
                        {"range", {-dmax, dmax}}});
    }
  }
  doc["images"] = images;
  doc["metrics"] = flat;

  write_json_file(doc, opt.out / "metrics.json");
  write_series_csv(opt.out / "series.csv", frame_keys, series_rows);
  write_spectra_csv(opt.out / "spectra.csv", spectrum_rows);
  write_pdf_csv(opt.out / "pdf.csv", pdf_rows);
  say("[compare] wrote " + (opt.out / "metrics.json").string() + ", series.csv, spectra.csv, pdf.csv, " +
      std::to_string(images.size()) + " images");
}

}  // namespace mpapic::compare

#include "compare/run_inputs.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <regex>

#include <vtkUnstructuredGrid.h>

#include "compare/resample.hpp"
#include "compare/restriction.hpp"
#include "data_formats/foam_native.hpp"
#include "data_formats/foam_vtk.hpp"
#include "data_formats/grid_frame.hpp"
#include "data_formats/json_file.hpp"

namespace mpapic::compare {
namespace fs = std::filesystem;
using nlohmann::json;

SampledFrame RunSeries::at(double t, double eps) {
  auto it = std::lower_bound(times.begin(), times.end(), t - eps);
  std::size_t i = it - times.begin();
  if (i < times.size() && std::abs(times[i] - t) <= eps) return cached(i);
  if (i == 0 || i >= times.size()) throw InputError(dir.string() + ": no frame around t = " + std::to_string(t));
  return interpolate_in_time(cached(i - 1), cached(i), t);
}

const SampledFrame& RunSeries::cached(std::size_t i) {
  auto it = cache_.find(i);
  if (it != cache_.end()) return it->second;
  while (cache_.size() >= 2) cache_.erase(cache_.begin());
  return cache_.emplace(i, load(i)).first->second;
}

namespace {

// The APIC solver's output: fields.pvd + fields_NNNNN.vti on the case grid, or on a grid refined
// by an integer ratio per axis and restricted onto it by cell averages (restriction.hpp).
class GridSeries : public RunSeries {
 public:
  GridSeries(const fs::path& d, const SampleGrid& g) : grid_(g) {
    dir = d;
    solver = "apic";
    pvd_ = d / "fields.pvd";
    entries_ = reading(pvd_, [&] { return read_pvd(pvd_); });
    std::sort(entries_.begin(), entries_.end(), [](auto& a, auto& b) { return a.time < b.time; });
    for (auto& e : entries_) times.push_back(e.time);
  }
  SampledFrame load(std::size_t i) override {
    const fs::path f = pvd_.parent_path() / entries_[i].file;
    GridFrame gf = reading(f, [&] { return read_vti(f); });
    const std::array<int, 3> ratio = refinement_ratio(gf, grid_, f);  // all 1: the case grid itself
    const FieldArray* v = gf.find("velocity");
    if (!v || v->components != 3) throw InputError(f.string() + ": no 3-component point array 'velocity'");
    if (v->values.size() != 3 * gf.point_count()) throw InputError(f.string() + ": 'velocity' has the wrong length");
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
    if (ratio != std::array<int, 3>{1, 1, 1}) return restrict_to_grid(s, gf.cells, ratio, grid_);
    return s;
  }

 private:
  SampleGrid grid_;
  fs::path pvd_;
  std::vector<PvdEntry> entries_;
};

// OpenFOAM cell data resampled onto the grid; where each frame's mesh comes from is the
// subclass's: the case itself (native) or foamToVTK's files.
class FoamSeries : public RunSeries {
 public:
  FoamSeries(const fs::path& d, const SampleGrid& g, const std::string& velocity) : grid_(g), velocity_(velocity) {
    dir = d;
    solver = "openfoam";
  }
  SampledFrame load(std::size_t i) override {
    const fs::path where = frame_path(i);
    auto mesh = reading(where, [&] { return mesh_at(i); });
    if (!resampler_ || !resampler_->same_mesh(mesh)) {
      if (const std::string gap = uncovered_domain(mesh, grid_); !gap.empty())
        throw InputError(dir.string() + ": the OpenFOAM mesh does not cover the case grid: it misses " + gap +
                         " (the case file's [domain] must lie inside the mesh, in the mesh's length unit)");
      resampler_ = std::make_unique<CellResampler>(mesh, grid_);
    }
    SampledFrame s;
    s.time = times[i];
    int nc = 0;
    s.velocity = reading(where, [&] { return resampler_->sample(mesh, velocity_, nc); });
    if (nc != 3)
      throw InputError(where.string() + ": cell array '" + velocity_ + "' has " + std::to_string(nc) + " components, expected 3 (a velocity)");
    s.valid = resampler_->inside();
    return s;
  }

 protected:
  virtual vtkSmartPointer<vtkUnstructuredGrid> mesh_at(std::size_t i) = 0;
  virtual fs::path frame_path(std::size_t i) const = 0;

 private:
  SampleGrid grid_;
  std::string velocity_;
  std::unique_ptr<CellResampler> resampler_;
};

// An OpenFOAM case as it is (time folders, reconstructed or processor*/), read by VTK's
// OpenFOAM reader.
class FoamCaseSeries : public FoamSeries {
 public:
  FoamCaseSeries(const fs::path& d, const SampleGrid& g, const std::string& velocity) : FoamSeries(d, g, velocity) {
    reader_ = reading(d, [&] { return std::make_unique<FoamCaseReader>(d, velocity); });
    times = reader_->layout().times;
  }

 protected:
  vtkSmartPointer<vtkUnstructuredGrid> mesh_at(std::size_t i) override { return reader_->internal_mesh(i); }
  fs::path frame_path(std::size_t i) const override { return reader_->time_folder(i); }

 private:
  std::unique_ptr<FoamCaseReader> reader_;
};

// foamToVTK's output (VTK/*.vtm.series or *.vtk.series), for a folder that has only that.
class FoamVtkSeries : public FoamSeries {
 public:
  FoamVtkSeries(const fs::path& d, const SampleGrid& g, const std::string& velocity) : FoamSeries(d, g, velocity) {
    entries_ = reading(d / "VTK", [&] { return list_foam_series(d); });
    for (auto& e : entries_) times.push_back(e.time);
  }

 protected:
  vtkSmartPointer<vtkUnstructuredGrid> mesh_at(std::size_t i) override { return read_foam_internal(entries_[i].file); }
  fs::path frame_path(std::size_t i) const override { return entries_[i].file; }

 private:
  std::vector<FoamSeriesEntry> entries_;
};

std::optional<double> number_at(const json& o, const char* key) {
  if (o.is_object() && o.contains(key) && o[key].is_number()) return o[key].get<double>();
  return std::nullopt;
}
json or_null(std::optional<double> v) { return v ? json(*v) : json(nullptr); }

}  // namespace

std::unique_ptr<RunSeries> open_run(const fs::path& dir, const SampleGrid& g, const std::string& foam_velocity) {
  if (!fs::is_directory(dir)) throw InputError(dir.string() + ": no such run directory");
  if (fs::exists(dir / "fields.pvd")) return std::make_unique<GridSeries>(dir, g);
  if (is_foam_case(dir)) return std::make_unique<FoamCaseSeries>(dir, g, foam_velocity);
  bool vtk = fs::is_directory(dir / "VTK");
  for (auto& e : fs::directory_iterator(dir))
    if (e.path().string().ends_with(".vtm.series") || e.path().string().ends_with(".vtk.series")) vtk = true;
  if (vtk) return std::make_unique<FoamVtkSeries>(dir, g, foam_velocity);
  throw InputError(dir.string() + ": not a run compare reads: no fields.pvd (an APIC run), no system/controlDict (an "
                   "OpenFOAM case) and no VTK/ (foamToVTK output)");
}

json read_run_json(const fs::path& dir) {
  const fs::path f = dir / "run.json";
  if (!fs::exists(f)) return nullptr;
  json j = reading(f, [&] { return read_json_file(f); });
  if (!j.is_object()) throw InputError(f.string() + ": expected a JSON object, got " + std::string(j.type_name()));
  return j;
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

std::optional<RecordedCase> recorded_case(const json& rj, const fs::path& dir) {
  if (!rj.is_object()) return std::nullopt;
  const std::string where = (dir / "run.json").string();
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

namespace {
// OpenFOAM's solver log: "Time = 0.01" opens a step; every "Solving for p, ... No
// Iterations N" line inside it adds N (the PIMPLE correctors' solves together).
void scan_foam_log(const fs::path& log, json& rec) {
  std::ifstream in(log);
  if (!in) return;
  static const std::regex time_line(R"(^Time = )"), p_line(R"(Solving for p,.*No Iterations (\d+))");
  std::string line;
  long steps = 0, current = 0, total = 0, most = 0;
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_search(line, time_line)) {
      if (steps > 0) most = std::max(most, current);
      ++steps, current = 0;
    } else if (steps > 0 && std::regex_search(line, m, p_line)) {
      long n = std::stol(m[1]);
      current += n, total += n;
    }
  }
  if (steps > 0) most = std::max(most, current);
  if (steps == 0) return;
  rec["steps"] = steps;
  rec["pressure_iterations"] = {{"mean", double(total) / double(steps)}, {"max", most}};
}
}  // namespace

json solver_record(const RunSeries& run) {
  json rec = {{"wall_seconds", nullptr}, {"steps", nullptr}, {"pressure_iterations", nullptr}, {"status", nullptr}, {"mesh", nullptr},
              {"log", nullptr}};
  if (run.solver == "apic") {
    const json& rj = run.run_json;
    rec["wall_seconds"] = or_null(number_at(rj, "wall_seconds"));
    rec["steps"] = or_null(number_at(rj, "steps"));
    if (rj.is_object() && rj.contains("pressure_iterations") && rj["pressure_iterations"].is_object())
      rec["pressure_iterations"] = {{"mean", or_null(number_at(rj["pressure_iterations"], "mean"))},
                                    {"max", or_null(number_at(rj["pressure_iterations"], "max"))}};
    if (rj.is_object() && rj.contains("status") && rj["status"].is_string()) rec["status"] = rj["status"];
    return rec;
  }
  const fs::path f = run.dir / "foam_run.json";
  if (!fs::exists(f)) return rec;
  json fj = reading(f, [&] { return read_json_file(f); });
  if (!fj.is_object()) return rec;
  std::string solver = fj.contains("solver") && fj["solver"].is_string() ? fj["solver"].get<std::string>() : "pimpleFoam";
  if (fj.contains("mesh") && fj["mesh"].is_string()) rec["mesh"] = fj["mesh"];
  if (fj.contains("wall_seconds") && fj["wall_seconds"].is_object()) {
    double all = 0;
    for (auto& [k, v] : fj["wall_seconds"].items())
      if (v.is_number()) all += v.get<double>();
    rec["wall_seconds"] = all;  // every step mpapic foam ran: mesh utilities, solver (and foamToVTK, reconstructPar if asked)
    rec["solver_seconds"] = or_null(number_at(fj["wall_seconds"], solver.c_str()));
  }
  const fs::path log = run.dir / ("log." + solver);
  if (fs::exists(log)) {
    rec["log"] = fs::absolute(log).lexically_normal().string();
    scan_foam_log(log, rec);
  }
  return rec;
}

}  // namespace mpapic::compare

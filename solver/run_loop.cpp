#include "solver/run_loop.hpp"

#include <csignal>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <omp.h>
#include <sstream>
#include <utility>

#include "data_formats/case_geometry.hpp"
#include "data_formats/checkpoint.hpp"
#include "data_formats/exit_code.hpp"
#include "data_formats/file_write.hpp"
#include "data_formats/force_coefficients.hpp"
#include "data_formats/provenance.hpp"
#include "data_formats/time_series_csv.hpp"
#include "mpapic_version.hpp"
#include "solver/apic_transfer.hpp"
#include "solver/simulation.hpp"

namespace mpapic {
namespace {

// Mean over the 2^k neighbours of a staggered field around cell c (k = number of axes
// the location is not centred along): the value at the cell centre.
template <int Dim>
double at_cell_centre(const GridShape<Dim>& g, const StaggeredField<Dim>& f, const Index<Dim>& c) {
  std::vector<int> axes;
  for (int a = 0; a < Dim; ++a)
    if (!f.stagger[a]) axes.push_back(a);
  const int corners = 1 << axes.size();
  double s = 0;
  for (int m = 0; m < corners; ++m) {
    Index<Dim> i = c;
    for (std::size_t k = 0; k < axes.size(); ++k)
      if (m & (1 << k)) {
        i[axes[k]] += 1;
        if (g.periodic[axes[k]] && i[axes[k]] >= g.n[axes[k]]) i[axes[k]] = 0;
      }
    s += f(i);
  }
  return s / corners;
}

std::string frame_name(int k) {
  std::ostringstream s;
  s << "fields_" << std::setw(5) << std::setfill('0') << k << ".vti";
  return s.str();
}

// k for "fields_k.vti" (five digits), else -1.
int frame_index(const std::string& n) {
  if (n.size() != 16 || !n.starts_with("fields_") || !n.ends_with(".vti") ||
      !std::all_of(n.begin() + 7, n.begin() + 12, [](char ch) { return ch >= '0' && ch <= '9'; }))
    return -1;
  return std::stoi(n.substr(7, 5));
}

// SIGTERM (Slurm's time limit, kill) and SIGINT (Ctrl-C) only set this flag; the loop
// checks it after each step, writes a checkpoint and returns exit_interrupted.
volatile std::sig_atomic_t stop_signal = 0;
extern "C" void on_stop_signal(int sig) { stop_signal = sig; }

// Installs the handlers for one run and puts the previous ones back.
class StopSignals {
 public:
  StopSignals() {
    stop_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    sigaction(SIGTERM, &sa, &old_term_);
    sigaction(SIGINT, &sa, &old_int_);
  }
  ~StopSignals() {
    sigaction(SIGTERM, &old_term_, nullptr);
    sigaction(SIGINT, &old_int_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_term_ {}, old_int_ {};
};

// What `mpapic run` writes into its --out: a rerun removes these (and their temporaries)
// first, so old frames or an old run.json never sit beside new ones. A folder that holds
// other files and no run.json is not a run folder: refused, nothing is removed.
bool written_by_run(const std::string& name) {
  std::string n = name;
  if (n.size() > 5 && n.front() == '.' && n.ends_with(".tmp")) n = n.substr(1, n.size() - 5);
  if (n == "run.json" || n == "fields.pvd" || n == "probes.csv" || n == "forces.csv" || n == "checkpoint.h5") return true;
  return frame_index(n) >= 0;
}

void prepare_output(const std::filesystem::path& out) {
  namespace fs = std::filesystem;
  require_writable_directory(out, "output directory (--out)");
  std::vector<fs::path> ours;
  bool other = false;
  for (const auto& e : fs::directory_iterator(out)) {
    if (written_by_run(e.path().filename().string())) ours.push_back(e.path());
    else other = true;
  }
  if (other && !fs::exists(out / "run.json"))
    throw PathError(out.string() + ": the output directory (--out) holds files that are not from mpapic run "
                    "(no run.json); expected a new, empty or earlier run directory");
  for (const auto& f : ours) fs::remove(f);
}

// A time step this much shorter than the output interval makes no progress worth having:
// a velocity of 1e300 (dt ~ 1e-300) would loop at t = 0 for ever, and 2^31 (dt ~ 1e-10)
// would take 10^8 steps per frame. A million steps per frame is far beyond any case here
// (the shipped cases take 10 to 30). Stop it as a blow-up naming the cause.
constexpr double dt_floor_fraction = 1e-6;

// Streams (probes.csv, forces.csv) are appended row by row; a failed write stops the run.
void check_stream(const std::ostream& s, const std::filesystem::path& file) {
  if (!s) throw WriteError(file.string() + ": write failed (disk full?)");
}

// Loop state a restart needs besides the simulation's (Simulation::save_state).
std::int64_t checkpoint_integer(const Checkpoint& cp, const std::string& name, const std::filesystem::path& file) {
  const auto it = cp.integers.find(name);
  if (it == cp.integers.end() || it->second.size() != 1) throw PathError(file.string() + ": no '" + name + "' (not written by mpapic run)");
  return it->second[0];
}

// The checkpoint of --restart, checked against the case it is asked to continue.
Checkpoint read_restart_checkpoint(const Case& c, const std::filesystem::path& out) {
  const std::filesystem::path file = checkpoint_file(out);
  if (!std::filesystem::exists(file))
    throw PathError(file.string() + ": no checkpoint to restart from (--restart needs one: time.checkpoint_interval "
                    "> 0 writes them, and SIGTERM/SIGINT write one)");
  Checkpoint cp;
  try {
    cp = read_checkpoint(file);
  } catch (const std::runtime_error& e) {
    throw PathError(e.what());
  }
  const auto toml = cp.attributes.find("case_toml");
  if (toml == cp.attributes.end()) throw PathError(file.string() + ": no case_toml (not written by mpapic run)");
  if (toml->second != c.resolved_toml)
    throw PathError(file.string() + ": written by another case or other --set values than " + c.name +
                    " now has; restart with the same case file and --set options (run.json holds them)");
  return cp;
}

// A restart cuts the run directory back to what it held when the checkpoint was written:
// rows appended and frames written after it go (the continued run writes them again, bit
// for bit), so nothing is duplicated or missing.
void cut_back_to_checkpoint(const std::filesystem::path& out, const Checkpoint& cp, std::vector<PvdEntry>& pvd) {
  namespace fs = std::filesystem;
  const fs::path file = checkpoint_file(out);
  for (const char* name : {"probes", "forces"}) {
    const fs::path csv = out / (std::string(name) + ".csv");
    const auto bytes = static_cast<std::uintmax_t>(checkpoint_integer(cp, std::string("run/") + name + "_bytes", file));
    std::error_code ec;
    const std::uintmax_t size = fs::file_size(csv, ec);
    if (ec || size < bytes)
      throw PathError(csv.string() + ": shorter than when " + file.string() + " was written (" +
                      std::to_string(bytes) + " bytes); the run directory was changed, cannot restart");
    fs::resize_file(csv, bytes);
  }
  const int frames = static_cast<int>(checkpoint_integer(cp, "run/frame", file)) + 1;
  const auto times = cp.arrays.find("run/frame_times");
  if (times == cp.arrays.end() || static_cast<int>(times->second.size()) != frames)
    throw PathError(file.string() + ": no run/frame_times for its " + std::to_string(frames) + " frames");
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string n = e.path().filename().string();
    const bool temporary = n.size() > 5 && n.front() == '.' && n.ends_with(".tmp") && written_by_run(n);
    if (temporary || frame_index(n) >= frames) fs::remove(e.path());
  }
  pvd.clear();
  for (int k = 0; k < frames; ++k) {
    if (!fs::exists(out / frame_name(k)))
      throw PathError((out / frame_name(k)).string() + ": missing, but " + file.string() + " lists it; cannot restart");
    pvd.push_back({times->second[k], frame_name(k)});
  }
  write_pvd(pvd, out / "fields.pvd");
}

// ---------------------------------------------------------------------------------------
// What watches the time loop, in the manner of OpenFOAM's function objects: the loop
// advances the simulation and tells each of these; none of them changes the flow.

using json = nlohmann::json;

// probes.csv and forces.csv, a row per step: velocity, pressure and microrotation at each
// probe; each obstacle's force and coefficients as the OpenFOAM side writes them
// (data_formats/time_series_csv.hpp), then both of the solver's force measurements by name
// (apic.force picks the shared one).
template <int Dim>
class SeriesFiles {
 public:
  SeriesFiles(const Case& c, const std::filesystem::path& out, bool append)
      : c_(c), probes_file_(out / "probes.csv"), forces_file_(out / "forces.csv") {
    const auto mode = append ? std::ios::app : std::ios::out;
    probes_.open(probes_file_, mode);
    forces_.open(forces_file_, mode);
    check();
    if (!append) {
      probes_ << csv_header_line(probes_csv_columns(c, true));
      std::vector<std::string> force_columns = forces_csv_columns(c);
      for (auto& col : apic_force_columns(c)) force_columns.push_back(std::move(col));
      forces_ << forces_csv_head(c, force_columns);
    }
    flush();
  }

  void after_step(const Simulation<Dim>& sim, const StepReport& r) {
    std::vector<double> row;
    for (const auto& p : c_.probes) {
      std::array<double, Dim> x;
      for (int a = 0; a < Dim; ++a) x[a] = p.position[a];
      for (int a = 0; a < Dim; ++a) row.push_back(sample_linear<Dim>(sim.grid(), sim.velocity()[a], x));
      row.push_back(sample_linear<Dim>(sim.grid(), sim.pressure(), x));
      for (int k = 0; k < Simulation<Dim>::NW; ++k) row.push_back(sample_linear<Dim>(sim.grid(), sim.microrotation()[k], x));
    }
    probes_ << csv_row_line(sim.time(), row);
    row.clear();
    const bool cv = c_.apic.force == ForceMeasure::control_volume;
    for (std::size_t k = 0; k < c_.obstacles.size(); ++k)
      append_force_values(row, c_, c_.obstacles[k], cv ? r.force_control_volume[k] : r.force[k]);
    for (std::size_t k = 0; k < c_.obstacles.size(); ++k)
      append_apic_force_values(row, c_, c_.obstacles[k], r.force_control_volume[k], r.force[k]);
    forces_ << csv_row_line(sim.time(), row);
  }
  // On the disk, checked: before a frame, and before a checkpoint records the lengths.
  void flush() {
    probes_.flush();
    forces_.flush();
    check();
  }
  void save(Checkpoint& cp) {
    flush();
    cp.integers["run/probes_bytes"] = {static_cast<std::int64_t>(probes_.tellp())};
    cp.integers["run/forces_bytes"] = {static_cast<std::int64_t>(forces_.tellp())};
  }
  void close() {
    probes_.close();
    forces_.close();
    check();
  }

 private:
  // A failed write stops the run.
  void check() const {
    check_stream(probes_, probes_file_);
    check_stream(forces_, forces_file_);
  }
  const Case& c_;
  std::filesystem::path probes_file_, forces_file_;
  std::ofstream probes_, forces_;
};

// run.json (data_formats/run_json.md): provenance, a record per frame, the loop's counters
// and the status. Rewritten atomically at the start, after every frame and at the end, so
// its frames are the complete ones and a killed run says "running".
template <int Dim>
class RunRecord {
 public:
  RunRecord(const Case& c, const std::filesystem::path& out, std::chrono::steady_clock::time_point wall_start)
      : out_(out), wall_start_(wall_start) {
    doc_["case"] = c.name;
    doc_["case_toml"] = c.resolved_toml;
    doc_["overrides"] = c.overrides;
    doc_["provenance"] = provenance_block();
    doc_["threads"] = omp_get_max_threads();
    for (const char* var : {"OMP_WAIT_POLICY", "GOMP_SPINCOUNT"}) doc_[var] = std::getenv(var) ? std::getenv(var) : "";
    doc_["dimension"] = Dim;
    doc_["cells"] = std::vector<int>(c.domain.cells.begin(), c.domain.cells.begin() + Dim);
    doc_["h"] = c.domain.h();
    doc_["frames"] = json::array();
    doc_["status"] = "running";
  }

  // run.json as it was at the checkpoint (its frames are the ones kept), plus this restart.
  void restore(const Checkpoint& cp, const Simulation<Dim>& sim, const std::filesystem::path& file) {
    const json before = json::parse(cp.attributes.at("run/json"), nullptr, false);
    if (before.is_discarded() || !before.is_object()) throw PathError(file.string() + ": run/json is not a JSON object");
    // The first run's provenance stays; each restart's process is listed with its own.
    const json restarted = {{"provenance", doc_["provenance"]}, {"threads", doc_["threads"]},
                            {"from_time", sim.time()}, {"from_step", sim.step_index()}};
    doc_ = before;
    doc_["status"] = "running";
    doc_["restarts"].push_back(restarted);
    pressure_sum_ = checkpoint_integer(cp, "run/pressure_sum", file);
    pressure_max_ = static_cast<int>(checkpoint_integer(cp, "run/pressure_max", file));
    const auto loop = cp.arrays.find("run/loop");
    if (loop == cp.arrays.end() || loop->second.size() != 2)
      throw PathError(file.string() + ": no run/loop (max divergence, wall seconds)");
    max_divergence_ = loop->second[0];
    wall_before_ = loop->second[1];
  }

  void after_step(const StepReport& r) {
    pressure_sum_ += r.pressure_iterations;
    pressure_max_ = std::max(pressure_max_, r.pressure_iterations);
    max_divergence_ = std::max(max_divergence_, r.max_divergence);
  }

  void add_frame(const Simulation<Dim>& sim, int k, const std::string& file) {
    const auto& b = sim.budget();
    json f;
    f["index"] = k;
    f["time"] = sim.time();
    f["step"] = sim.step_index();
    f["file"] = file;
    f["kinetic_energy"] = sim.kinetic_energy();
    f["microrotation_energy"] = sim.microrotation_energy();
    f["total_energy"] = sim.kinetic_energy() + sim.microrotation_energy();
    f["injection"] = b.injection;
    f["dissipation"] = b.dissipation;
    f["predicted_exchange_change"] = b.injection - b.dissipation;
    json ch;
    for (int p = 0; p < static_cast<int>(Phase::count); ++p) ch[phase_names[p]] = b.change[p];
    f["measured_change"] = ch;
    f["particles"] = sim.particles().size();
    doc_["frames"].push_back(f);
    doc_["steps"] = sim.step_index();
    doc_["end_time"] = sim.time();
    doc_["particles"] = sim.particles().size();
    doc_["transfer_channels"] = sim.transfer_channels();
    write();
  }

  void finish(const Simulation<Dim>& sim, const std::string& status, const std::string& message) {
    doc_["status"] = status;
    finish_provenance(doc_["provenance"]);
    if (!message.empty()) doc_["message"] = message;
    doc_["steps"] = sim.step_index();
    doc_["end_time"] = sim.time();
    doc_["wall_seconds"] = wall_seconds();
    json ph;
    for (int p = 0; p < static_cast<int>(Phase::count); ++p) ph[phase_names[p]] = sim.phase_seconds()[p];
    doc_["phase_seconds"] = ph;
    doc_["pressure_iterations"] = {
        {"mean", sim.step_index() > 0 ? double(pressure_sum_) / sim.step_index() : 0.0}, {"max", pressure_max_}};
    doc_["max_relative_divergence"] = max_divergence_;
    doc_["particles"] = sim.particles().size();
    write();
  }

  // Invalid UTF-8 (a name from --set) is replaced rather than ending the run unrecorded.
  void write() const {
    write_text_file(out_ / "run.json", doc_.dump(2, ' ', false, json::error_handler_t::replace) + "\n");
  }
  void save(Checkpoint& cp) const {
    cp.attributes["run/json"] = doc_.dump(-1, ' ', false, json::error_handler_t::replace);
    cp.integers["run/pressure_sum"] = {pressure_sum_};
    cp.integers["run/pressure_max"] = {pressure_max_};
    cp.arrays["run/loop"] = {max_divergence_, wall_seconds()};
  }
  // This run's seconds and those of the runs a restart continues.
  double wall_seconds() const {
    return wall_before_ + std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
  }

 private:
  std::filesystem::path out_;
  std::chrono::steady_clock::time_point wall_start_;
  json doc_;
  long pressure_sum_ = 0;
  int pressure_max_ = 0;
  double max_divergence_ = 0, wall_before_ = 0;
};

// fields_NNNNN.vti and the fields.pvd that lists them with their times.
template <int Dim>
class FieldFrames {
 public:
  explicit FieldFrames(const std::filesystem::path& out) : out_(out) {}
  // A restart: the frames kept on the disk, the last one written at `frame`.
  void restore(const Checkpoint& cp) {
    cut_back_to_checkpoint(out_, cp, pvd_);
    frame_ = static_cast<int>(checkpoint_integer(cp, "run/frame", checkpoint_file(out_)));
  }
  void write_first(const Simulation<Dim>& sim, RunRecord<Dim>& record) { write(sim, record, frame_); }
  void write_next(const Simulation<Dim>& sim, RunRecord<Dim>& record) { write(sim, record, ++frame_); }
  int frame() const { return frame_; }
  void save(Checkpoint& cp) const {
    cp.integers["run/frame"] = {frame_};
    auto& times = cp.arrays["run/frame_times"];
    for (const auto& e : pvd_) times.push_back(e.time);
  }

 private:
  void write(const Simulation<Dim>& sim, RunRecord<Dim>& record, int k) {
    const std::string name = frame_name(k);
    write_vti(field_frame(sim), out_ / name);
    pvd_.push_back({sim.time(), name});
    write_pvd(pvd_, out_ / "fields.pvd");
    record.add_frame(sim, k, name);
  }
  std::filesystem::path out_;
  std::vector<PvdEntry> pvd_;
  int frame_ = 0;
};

// When the loop stops to write: every output interval (dt is shortened to land on it) and
// after the first step past each multiple of time.checkpoint_interval (dt is not).
class OutputClock {
 public:
  OutputClock(const TimeSpec& t, int frame, double now)
      : interval_(t.output_interval), end_(t.end), checkpoint_interval_(t.checkpoint_interval),
        next_output_(std::min(end_, (frame + 1) * interval_)),
        next_checkpoint_(checkpoint_interval_ > 0 ? checkpoint_after(now) : end_ * 2) {}
  bool done(double t) const { return t >= end_ * (1 - 1e-12); }
  double next_output() const { return next_output_; }
  double end() const { return end_; }
  double interval() const { return interval_; }
  bool output_due(double t, int frame) {
    if (std::abs(t - next_output_) > 1e-9 * std::max(1.0, end_)) return false;
    next_output_ = std::min(end_, (frame + 2) * interval_);
    return true;
  }
  bool checkpoint_due(double t) {
    if (done(t) || t < next_checkpoint_ * (1 - 1e-12)) return false;
    next_checkpoint_ = checkpoint_after(t);
    return true;
  }

 private:
  // The first multiple of checkpoint_interval after t (a restart's checkpoint is behind it).
  double checkpoint_after(double t) const {
    return (std::floor(t / checkpoint_interval_ * (1 + 1e-12)) + 1) * checkpoint_interval_;
  }
  double interval_, end_, checkpoint_interval_, next_output_, next_checkpoint_;
};

// The progress line: simulation time, steps per second, time left, pressure iterations;
// redrawn on a terminal, a line every 10 s into a log.
class Progress {
 public:
  Progress(bool quiet, std::chrono::steady_clock::time_point wall_start)
      : quiet_(quiet), tty_(isatty(fileno(stdout))), wall_start_(wall_start), last_(wall_start) {}
  template <int Dim>
  void show(const Simulation<Dim>& sim, const StepReport& r, double end) {
    const auto now = std::chrono::steady_clock::now();
    const double since = std::chrono::duration<double>(now - last_).count();
    if (quiet_ || !(tty_ ? since > 0.2 : since > 10.0)) return;
    const double wall = std::chrono::duration<double>(now - wall_start_).count();
    const double rate = sim.step_index() / wall, per_time = wall / std::max(sim.time(), 1e-300);
    std::ostringstream line;
    line << std::fixed << std::setprecision(4) << "t = " << sim.time() << " / " << end << "  step " << sim.step_index()
         << "  " << std::setprecision(1) << rate << " steps/s  left " << std::setprecision(0)
         << per_time * (end - sim.time()) << " s  pressure its " << r.pressure_iterations;
    if (tty_) std::cout << "\r" << line.str() << "\033[K" << std::flush;
    else std::cout << line.str() << "\n" << std::flush;
    last_ = now;
  }
  // Ends a redrawn line before anything else is printed.
  void close_line() const {
    if (tty_ && !quiet_) std::cout << "\n";
  }

 private:
  bool quiet_, tty_;
  std::chrono::steady_clock::time_point wall_start_, last_;
};

// The step the simulation chose, refused as a blow-up when it is not finite, below the
// floor, or too small to move the clock.
template <int Dim>
double checked_dt(Simulation<Dim>& sim, const OutputClock& clock) {
  const double dt = sim.choose_dt(clock.next_output());
  const double floor = dt_floor_fraction * clock.interval();
  if (!std::isfinite(dt) || !(dt >= floor) || !(sim.time() + dt > sim.time())) {
    std::ostringstream m;
    m << "time step dt = " << dt << " at t = " << sim.time() << " (step " << sim.step_index() << ") is "
      << (std::isfinite(dt) ? "below the floor " : "not finite; the floor is ") << floor << " (" << dt_floor_fraction
      << " x time.output_interval): the fastest velocity on the grid, particles or "
      << "walls (domain.wall_velocity, obstacle angular_velocity) is too large or not finite";
    throw BlowUp(m.str());
  }
  return dt;
}

// Everything a restart needs: the simulation's state, the case, the loop's counters, how
// long probes.csv and forces.csv were (flushed first, so the lengths are on the disk), the
// frames' times and run.json as they are now.
template <int Dim>
void write_run_checkpoint(const Simulation<Dim>& sim, const Case& c, SeriesFiles<Dim>& series,
                          const FieldFrames<Dim>& frames, const RunRecord<Dim>& record, const std::filesystem::path& out) {
  Checkpoint cp;
  series.save(cp);
  sim.save_state(cp);
  cp.attributes["case_toml"] = c.resolved_toml;
  cp.attributes["version"] = std::string(mpapic::version) + " (" + mpapic::git_revision + ")";
  record.save(cp);
  frames.save(cp);
  write_checkpoint(cp, checkpoint_file(out));
}

// ---------------------------------------------------------------------------------------
// The run: set up (or pick up from a checkpoint), step to the end telling the observers,
// and stop with the status run.json records.

template <int Dim>
int run_dim(const Case& c, const RunOptions& opt) {
  const auto wall_start = std::chrono::steady_clock::now();
  Checkpoint restart;
  if (opt.restart) restart = read_restart_checkpoint(c, opt.out);
  else prepare_output(opt.out);
  Simulation<Dim> sim(c);
  RunRecord<Dim> record(c, opt.out, wall_start);
  FieldFrames<Dim> frames(opt.out);
  if (opt.restart) {
    try {
      sim.restore_state(restart);
    } catch (const std::runtime_error& e) {
      throw PathError(checkpoint_file(opt.out).string() + ": " + e.what());
    }
    frames.restore(restart);
  }
  SeriesFiles<Dim> series(c, opt.out, opt.restart);
  if (opt.restart) record.restore(restart, sim, checkpoint_file(opt.out));
  record.write();  // "running", before the first frame (a restart: its frames so far)
  if (!opt.restart) frames.write_first(sim, record);

  OutputClock clock(c.time, frames.frame(), sim.time());
  Progress progress(opt.quiet, wall_start);
  StopSignals signals;
  try {
    while (!clock.done(sim.time())) {
      const StepReport r = sim.advance(checked_dt(sim, clock));
      record.after_step(r);
      series.after_step(sim, r);
      if (clock.output_due(sim.time(), frames.frame())) {
        series.flush();
        frames.write_next(sim, record);
      }
      if (clock.checkpoint_due(sim.time())) write_run_checkpoint(sim, c, series, frames, record, opt.out);
      if (stop_signal && !clock.done(sim.time())) {
        const int sig = stop_signal;
        write_run_checkpoint(sim, c, series, frames, record, opt.out);
        progress.close_line();
        std::ostringstream m;
        m << (sig == SIGTERM ? "SIGTERM" : "SIGINT") << " at t = " << sim.time() << " (step " << sim.step_index()
          << "): checkpoint written; continue with --restart";
        std::cerr << "interrupted: " << m.str() << "\n";
        record.finish(sim, "interrupted", m.str());
        return exit_interrupted;
      }
      progress.show(sim, r, clock.end());
    }
  } catch (const BlowUp& e) {
    progress.close_line();
    std::cerr << "error: " << e.what() << "\n";
    record.finish(sim, "blowup", e.what());
    return exit_status(ExitCode::blow_up);
  } catch (const WriteError& e) {
    progress.close_line();
    try {
      record.finish(sim, "write_failed", e.what());  // says so if run.json itself can still be written
    } catch (const WriteError&) {
    }
    throw;  // exit 1, the file named
  }
  progress.close_line();
  series.close();
  record.finish(sim, "completed", "");
  if (!opt.quiet)
    std::cout << "done: " << sim.step_index() << " steps to t = " << sim.time() << ", " << frames.frame() + 1
              << " frames in " << opt.out.string() << "\n";
  return exit_status(ExitCode::done);
}

}  // namespace

template <int Dim>
GridFrame field_frame(const Simulation<Dim>& s) {
  const auto& g = s.grid();
  const Case& c = s.spec();
  GridFrame f;
  f.dim = Dim;
  f.time = s.time();
  for (int a = 0; a < Dim; ++a) {
    f.cells[a] = g.n[a];
    f.origin[a] = g.origin[a] + 0.5 * g.h;
    f.spacing[a] = g.h;
  }
  auto& vel = f.add("velocity", 3);
  auto& p = f.add("pressure", 1);
  auto& vort = f.add("vorticity", 3);
  auto& micro = f.add("microrotation", 3);
  auto& solid = f.add("solid", 1);
  Microrotation<Dim> cv = make_microrotation<Dim>(g);
  curl_of_velocity<Dim>(g, s.constraints().sides, s.velocity(), cv);
  for (std::size_t l = 0; l < g.cell_count(); ++l) {
    const Index<Dim> i = GridShape<Dim>::unlinear(g.n, l);
    for (int a = 0; a < Dim; ++a) vel.values[3 * l + a] = at_cell_centre<Dim>(g, s.velocity()[a], i);
    p.values[l] = s.pressure().data[l];
    for (int r = 0; r < Simulation<Dim>::NW; ++r) {
      vort.values[3 * l + rotation_axis<Dim>(r)] = at_cell_centre<Dim>(g, cv[r], i);
      micro.values[3 * l + rotation_axis<Dim>(r)] = at_cell_centre<Dim>(g, s.microrotation()[r], i);
    }
    std::array<int, 3> cell{0, 0, 0};
    for (int a = 0; a < Dim; ++a) cell[a] = i[a];
    solid.values[l] = fluid_cell(c, cell) ? 0.0 : 1.0;
  }
  return f;
}

template GridFrame field_frame<2>(const Simulation<2>&);
template GridFrame field_frame<3>(const Simulation<3>&);

std::filesystem::path checkpoint_file(const std::filesystem::path& out) { return out / "checkpoint.h5"; }

int run_case(const Case& c, const RunOptions& options) {
  return c.domain.dim == 2 ? run_dim<2>(c, options) : run_dim<3>(c, options);
}

}  // namespace mpapic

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

std::string iso_time(std::time_t t) {
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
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

template <int Dim>
int run_dim(const Case& c, const RunOptions& opt) {
  namespace fs = std::filesystem;
  using json = nlohmann::json;
  const auto wall_start = std::chrono::steady_clock::now();
  Checkpoint restart;
  if (opt.restart) restart = read_restart_checkpoint(c, opt.out);
  else prepare_output(opt.out);
  Simulation<Dim> sim(c);
  if (opt.restart) {
    try {
      sim.restore_state(restart);
    } catch (const std::runtime_error& e) {
      throw PathError(checkpoint_file(opt.out).string() + ": " + e.what());
    }
  }
  constexpr int NW = Simulation<Dim>::NW;

  const fs::path probes_file = opt.out / "probes.csv", forces_file = opt.out / "forces.csv";
  std::vector<PvdEntry> pvd;
  if (opt.restart) cut_back_to_checkpoint(opt.out, restart, pvd);
  const auto mode = opt.restart ? std::ios::app : std::ios::out;
  std::ofstream probes(probes_file, mode), forces(forces_file, mode);
  check_stream(probes, probes_file);
  check_stream(forces, forces_file);
  // Columns and c_D, c_L as the OpenFOAM side writes them (data_formats/time_series_csv.hpp),
  // then both of the solver's force measurements by name (apic.force picks the shared one).
  if (!opt.restart) {
    probes << csv_header_line(probes_csv_columns(c, true));
    std::vector<std::string> force_columns = forces_csv_columns(c);
    for (auto& col : apic_force_columns(c)) force_columns.push_back(std::move(col));
    forces << csv_header_line(force_columns);
  }
  probes.flush();
  forces.flush();
  check_stream(probes, probes_file);
  check_stream(forces, forces_file);

  json run;
  run["case"] = c.name;
  run["case_toml"] = c.resolved_toml;
  run["overrides"] = c.overrides;
  run["version"] = mpapic::version;
  run["git_revision"] = mpapic::git_revision;
  run["host"] = host_name();
  run["build_flags"] = std::string(mpapic::build_compiler) + ", " + mpapic::build_flags;
  run["cpu_model"] = cpu_model();
  run["threads"] = omp_get_max_threads();
  for (const char* var : {"OMP_WAIT_POLICY", "GOMP_SPINCOUNT"})
    run[var] = std::getenv(var) ? std::getenv(var) : "";
  run["start_time"] = iso_time(std::time(nullptr));
  run["dimension"] = Dim;
  run["cells"] = std::vector<int>(c.domain.cells.begin(), c.domain.cells.begin() + Dim);
  run["h"] = c.domain.h();
  run["frames"] = json::array();
  run["status"] = "running";
  long pressure_sum = 0;
  int pressure_max = 0;
  double max_divergence = 0, wall_before = 0;  // wall_before: the seconds of the runs a restart continues
  int frame = 0;
  if (opt.restart) {
    // run.json as it was at the checkpoint (its frames are the ones kept), plus this restart.
    const fs::path file = checkpoint_file(opt.out);
    const json before = json::parse(restart.attributes.at("run/json"), nullptr, false);
    if (before.is_discarded() || !before.is_object()) throw PathError(file.string() + ": run/json is not a JSON object");
    const json restarted = {{"start_time", run["start_time"]}, {"host", run["host"]}, {"threads", run["threads"]},
                            {"from_time", sim.time()}, {"from_step", sim.step_index()}};
    run = before;
    run["status"] = "running";
    run["restarts"].push_back(restarted);
    frame = static_cast<int>(checkpoint_integer(restart, "run/frame", file));
    pressure_sum = checkpoint_integer(restart, "run/pressure_sum", file);
    pressure_max = static_cast<int>(checkpoint_integer(restart, "run/pressure_max", file));
    const auto& loop = restart.arrays["run/loop"];
    if (loop.size() != 2) throw PathError(file.string() + ": no run/loop (max divergence, wall seconds)");
    max_divergence = loop[0];
    wall_before = loop[1];
  }

  // run.json is rewritten (atomically) at the start, after every frame and at the end:
  // its frames are the complete ones, and a killed run says "running".
  // Invalid UTF-8 (a name from --set) is replaced rather than ending the run unrecorded.
  auto write_run_json = [&] {
    write_text_file(opt.out / "run.json", run.dump(2, ' ', false, json::error_handler_t::replace) + "\n");
  };
  auto write_frame = [&](int k) {
    const std::string name = frame_name(k);
    write_vti(field_frame(sim), opt.out / name);
    pvd.push_back({sim.time(), name});
    write_pvd(pvd, opt.out / "fields.pvd");
    const auto& b = sim.budget();
    json f;
    f["index"] = k;
    f["time"] = sim.time();
    f["step"] = sim.step_index();
    f["file"] = name;
    f["kinetic_energy"] = sim.kinetic_energy();
    f["microrotation_energy"] = sim.microrotation_energy();
    f["total_energy"] = sim.kinetic_energy() + sim.microrotation_energy();
    f["injection"] = b.injection;
    f["dissipation"] = b.dissipation;
    f["predicted_exchange_change"] = b.injection - b.dissipation;
    json ch;
    for (int p = 0; p < static_cast<int>(Phase::count); ++p) ch[phase_names[p]] = b.change[p];
    f["measured_change"] = ch;
    f["particles"] = std::as_const(sim).particles().size();
    run["frames"].push_back(f);
    run["steps"] = sim.step_index();
    run["end_time"] = sim.time();
    run["particles"] = std::as_const(sim).particles().size();
    run["transfer_channels"] = sim.transfer_channels();
    write_run_json();
  };
  auto wall_seconds = [&] {
    return wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  };
  // Everything a restart needs: the simulation's state, the loop's counters, how long
  // probes.csv and forces.csv were, the frames' times and run.json as they are now. The
  // streams are flushed first, so the lengths it records are on the disk.
  auto write_run_checkpoint = [&] {
    probes.flush();
    forces.flush();
    check_stream(probes, probes_file);
    check_stream(forces, forces_file);
    Checkpoint cp;
    sim.save_state(cp);
    cp.attributes["case_toml"] = c.resolved_toml;
    cp.attributes["version"] = std::string(mpapic::version) + " (" + mpapic::git_revision + ")";
    cp.attributes["run/json"] = run.dump(-1, ' ', false, json::error_handler_t::replace);
    cp.integers["run/frame"] = {frame};
    cp.integers["run/pressure_sum"] = {pressure_sum};
    cp.integers["run/pressure_max"] = {pressure_max};
    cp.integers["run/probes_bytes"] = {static_cast<std::int64_t>(probes.tellp())};
    cp.integers["run/forces_bytes"] = {static_cast<std::int64_t>(forces.tellp())};
    cp.arrays["run/loop"] = {max_divergence, wall_seconds()};
    auto& times = cp.arrays["run/frame_times"];
    for (const auto& e : pvd) times.push_back(e.time);
    write_checkpoint(cp, checkpoint_file(opt.out));
  };
  auto finish = [&](const std::string& status, const std::string& message) {
    const double wall = wall_seconds();
    run["status"] = status;
    if (!message.empty()) run["message"] = message;
    run["steps"] = sim.step_index();
    run["end_time"] = sim.time();
    run["wall_seconds"] = wall;
    json ph;
    for (int p = 0; p < static_cast<int>(Phase::count); ++p) ph[phase_names[p]] = sim.phase_seconds()[p];
    run["phase_seconds"] = ph;
    run["pressure_iterations"] = {{"mean", sim.step_index() > 0 ? double(pressure_sum) / sim.step_index() : 0.0},
                                  {"max", pressure_max}};
    run["max_relative_divergence"] = max_divergence;
    run["particles"] = std::as_const(sim).particles().size();
    write_run_json();
  };

  const bool tty = isatty(fileno(stdout));
  auto last_print = std::chrono::steady_clock::now();
  write_run_json();  // "running", before the first frame (a restart: its frames so far)
  if (!opt.restart) write_frame(frame);
  const double interval = c.time.output_interval, end = c.time.end;
  double next_output = std::min(end, (frame + 1) * interval);
  const double checkpoint_interval = c.time.checkpoint_interval;
  // The first multiple of checkpoint_interval after now (a restart's checkpoint is behind it).
  auto checkpoint_after = [&](double t) { return (std::floor(t / checkpoint_interval * (1 + 1e-12)) + 1) * checkpoint_interval; };
  double next_checkpoint = checkpoint_interval > 0 ? checkpoint_after(sim.time()) : end * 2;
  int last_iterations = 0;
  StopSignals signals;
  try {
    while (sim.time() < end * (1 - 1e-12)) {
      const double dt = sim.choose_dt(next_output);
      if (!std::isfinite(dt) || !(dt >= dt_floor_fraction * interval) || !(sim.time() + dt > sim.time())) {
        std::ostringstream m;
        m << "time step dt = " << dt << " at t = " << sim.time() << " (step " << sim.step_index() << ") is "
          << (std::isfinite(dt) ? "below the floor " : "not finite; the floor is ") << dt_floor_fraction * interval
          << " (" << dt_floor_fraction << " x time.output_interval): the fastest velocity on the grid, particles or "
          << "walls (domain.wall_velocity, obstacle angular_velocity) is too large or not finite";
        throw BlowUp(m.str());
      }
      const StepReport r = sim.advance(dt);
      pressure_sum += r.pressure_iterations;
      pressure_max = std::max(pressure_max, r.pressure_iterations);
      last_iterations = r.pressure_iterations;
      max_divergence = std::max(max_divergence, r.max_divergence);
      std::vector<double> row;
      for (const auto& p : c.probes) {
        std::array<double, Dim> x;
        for (int a = 0; a < Dim; ++a) x[a] = p.position[a];
        for (int a = 0; a < Dim; ++a) row.push_back(sample_linear<Dim>(sim.grid(), sim.velocity()[a], x));
        row.push_back(sample_linear<Dim>(sim.grid(), sim.pressure(), x));
        for (int r2 = 0; r2 < NW; ++r2) row.push_back(sample_linear<Dim>(sim.grid(), std::as_const(sim).microrotation()[r2], x));
      }
      probes << csv_row_line(sim.time(), row);
      row.clear();
      const bool cv = c.apic.force == ForceMeasure::control_volume;
      for (std::size_t k = 0; k < c.obstacles.size(); ++k)
        append_force_values(row, c, c.obstacles[k], cv ? r.force_control_volume[k] : r.force[k]);
      for (std::size_t k = 0; k < c.obstacles.size(); ++k)
        append_apic_force_values(row, c, c.obstacles[k], r.force_control_volume[k], r.force[k]);
      forces << csv_row_line(sim.time(), row);
      if (std::abs(sim.time() - next_output) <= 1e-9 * std::max(1.0, end)) {
        probes.flush();
        forces.flush();
        check_stream(probes, probes_file);
        check_stream(forces, forces_file);
        write_frame(++frame);
        next_output = std::min(end, (frame + 1) * interval);
      }
      // Checkpoints do not shorten dt: written after the first step past each multiple.
      const bool done = sim.time() >= end * (1 - 1e-12);
      if (!done && sim.time() >= next_checkpoint * (1 - 1e-12)) {
        write_run_checkpoint();
        next_checkpoint = checkpoint_after(sim.time());
      }
      if (stop_signal && !done) {
        const int sig = stop_signal;
        write_run_checkpoint();
        if (tty && !opt.quiet) std::cout << "\n";
        std::ostringstream m;
        m << (sig == SIGTERM ? "SIGTERM" : "SIGINT") << " at t = " << sim.time() << " (step " << sim.step_index()
          << "): checkpoint written; continue with --restart";
        std::cerr << "interrupted: " << m.str() << "\n";
        finish("interrupted", m.str());
        return exit_interrupted;
      }
      const auto now = std::chrono::steady_clock::now();
      const double since = std::chrono::duration<double>(now - last_print).count();
      if (!opt.quiet && (tty ? since > 0.2 : since > 10.0)) {
        const double wall = std::chrono::duration<double>(now - wall_start).count();
        const double rate = sim.step_index() / wall, per_time = wall / std::max(sim.time(), 1e-300);
        std::ostringstream line;
        line << std::fixed << std::setprecision(4) << "t = " << sim.time() << " / " << end << "  step "
             << sim.step_index() << "  " << std::setprecision(1) << rate << " steps/s  left " << std::setprecision(0)
             << per_time * (end - sim.time()) << " s  pressure its " << last_iterations;
        if (tty) std::cout << "\r" << line.str() << "\033[K" << std::flush;
        else std::cout << line.str() << "\n" << std::flush;
        last_print = now;
      }
    }
  } catch (const BlowUp& e) {
    if (tty && !opt.quiet) std::cout << "\n";
    std::cerr << "error: " << e.what() << "\n";
    finish("blowup", e.what());
    return 3;
  } catch (const WriteError& e) {
    if (tty && !opt.quiet) std::cout << "\n";
    try {
      finish("write_failed", e.what());  // says so if run.json itself can still be written
    } catch (const WriteError&) {
    }
    throw;  // exit 1, the file named
  }
  if (tty && !opt.quiet) std::cout << "\n";
  probes.close();
  forces.close();
  check_stream(probes, probes_file);
  check_stream(forces, forces_file);
  finish("completed", "");
  if (!opt.quiet)
    std::cout << "done: " << sim.step_index() << " steps to t = " << sim.time() << ", " << frame + 1
              << " frames in " << opt.out.string() << "\n";
  return 0;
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

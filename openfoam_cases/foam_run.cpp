#include "openfoam_cases/foam_run.hpp"

#include "process/child_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "data_formats/file_write.hpp"
#include "data_formats/force_coefficients.hpp"
#include "data_formats/time_series_csv.hpp"

namespace mpapic::openfoam {

std::string foam_path_problem(const std::filesystem::path& dir) {
  const std::string p = std::filesystem::absolute(dir).lexically_normal().string();
  for (char ch : p) {
    const unsigned char u = static_cast<unsigned char>(ch);
    if (u < 0x20 || u == 0x7F) return "it contains a control character";
    if (ch == ' ' || ch == '\t') return "it contains a space";
    if (std::string("\"'`\\$;&|<>(){}[]*?#!").find(ch) != std::string::npos)
      return std::string("it contains the character ") + ch;
  }
  return "";
}

namespace fs = std::filesystem;

namespace {

bool on_path(const std::string& exe) {
  const char* path = std::getenv("PATH");
  if (!path) return false;
  std::stringstream s(path);
  for (std::string dir; std::getline(s, dir, ':');)
    if (!dir.empty() && ::access((fs::path(dir) / exe).c_str(), X_OK) == 0) return true;
  return false;
}

std::string foam_project_dir() {
  const char* env = std::getenv("WM_PROJECT_DIR");
  return env && *env ? env : "/usr/share/openfoam";
}

bool is_nan_word(const std::string& w) {
  std::string l;
  for (char ch : w) l += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return l.find("nan") != std::string::npos || l.find("inf") == 0;
}

std::string read_file(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream b;
  b << in.rdbuf();
  return b.str();
}

// Numbers of a postProcessing line, parentheses removed: "0.1 (1 2 3)" -> 0.1 1 2 3.
std::vector<double> line_numbers(std::string line) {
  for (char& ch : line)
    if (ch == '(' || ch == ')' || ch == '\t') ch = ' ';
  std::vector<double> v;
  std::stringstream s(line);
  for (std::string w; s >> w;) {
    char* end = nullptr;
    double x = std::strtod(w.c_str(), &end);
    if (end == w.c_str()) return {};  // a word: not a data line
    v.push_back(x);
  }
  return v;
}

struct Table {
  std::vector<std::string> header;  // words of the last '#' line
  std::vector<std::vector<double>> rows;
};

// A postProcessing .dat file. A restart writes a new time folder; rows are merged by
// time so that a later folder replaces the overlap.
Table read_dat(const fs::path& file) {
  Table t;
  std::ifstream in(file);
  if (!in) throw FoamRunError("cannot read " + file.string());
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    if (line[0] == '#') {
      std::string h = line.substr(1);
      for (char& ch : h)
        if (ch == '(' || ch == ')') ch = ' ';
      std::stringstream s(h);
      t.header.clear();
      for (std::string w; s >> w;) t.header.push_back(w);
      continue;
    }
    auto v = line_numbers(line);
    if (!v.empty()) t.rows.push_back(std::move(v));
  }
  return t;
}

// The one file `name` under postProcessing/<function>/<start time>/ (the earliest start).
fs::path post_file(const FoamCase& fc, const std::string& function, const std::string& name) {
  fs::path dir = fc.dir / "postProcessing" / function;
  if (!fs::is_directory(dir)) throw FoamRunError("no " + dir.string() + " (the function object wrote nothing)");
  std::vector<std::pair<double, fs::path>> times;
  for (auto& e : fs::directory_iterator(dir))
    if (e.is_directory() && fs::exists(e.path() / name)) times.emplace_back(std::strtod(e.path().filename().c_str(), nullptr), e.path() / name);
  if (times.empty()) throw FoamRunError("no " + name + " under " + dir.string());
  std::sort(times.begin(), times.end());
  return times.front().second;
}

std::string number_text(double x) {
  std::ostringstream s;
  s.precision(10);
  s << x;
  return s.str();
}

}  // namespace

void parse_solver_log(const std::string& lines, SolverProgress& p) {
  std::stringstream s(lines);
  for (std::string line; std::getline(s, line);) {
    if (line.rfind("Time = ", 0) == 0) {
      p.time = std::strtod(line.c_str() + 7, nullptr);
      ++p.steps;
    } else if (line.rfind("Courant Number mean:", 0) == 0) {
      std::stringstream w(line.substr(20));
      std::string mean, max_word, max;
      w >> mean >> max_word >> max;
      if (is_nan_word(mean) || is_nan_word(max)) p.nan = true;
      p.courant_mean = std::strtod(mean.c_str(), nullptr);
      p.courant_max = std::strtod(max.c_str(), nullptr);
    } else if (line.find("Solving for") != std::string::npos) {
      auto at = line.find("Final residual = ");
      if (at != std::string::npos && is_nan_word(line.substr(at + 17, 4))) p.nan = true;
      at = line.find("Initial residual = ");
      if (at != std::string::npos && is_nan_word(line.substr(at + 19, 4))) p.nan = true;
    }
  }
}

void require_openfoam(const std::vector<FoamStep>& steps, bool parallel) {
  for (auto& st : steps)
    if (!on_path(st.utility))
      throw FoamRunError("OpenFOAM is missing: " + st.utility + " is not on PATH (install Debian's openfoam, "
                         "scripts/install_deps.sh; the Debian binaries live in /usr/bin)");
  if (!fs::is_directory(fs::path(foam_project_dir()) / "etc"))
    throw FoamRunError("OpenFOAM's etc files are missing: " + foam_project_dir() + "/etc does not exist (set WM_PROJECT_DIR)");
  const std::string launcher = parallel ? parallel_launcher(2).front() : "";
  if (parallel && !on_path(launcher))
    throw FoamRunError(launcher + " is not on PATH (" + (launcher == "srun" ? "Slurm's slurm-client" : "install openmpi-bin") +
                       ") but --np > 1 was asked for");
}

std::string tail_lines(const fs::path& file, int n) {
  std::ifstream in(file);
  std::deque<std::string> last;
  for (std::string line; std::getline(in, line);) {
    last.push_back(line);
    if (static_cast<int>(last.size()) > n) last.pop_front();
  }
  std::string s;
  for (auto& l : last) s += "    " + l + "\n";
  return s;
}

std::vector<std::string> parallel_launcher(int np) {
  const char* env = std::getenv("MPAPIC_FOAM_LAUNCHER");
  const std::string launcher = env && *env ? env : "mpirun";
  // Inside a Slurm allocation srun starts the ranks on the allocated cores (and nodes).
  // (--mpi=pmix: how Debian's Open MPI and Slurm find each other; MPAPIC_SRUN_MPI overrides it.)
  if (launcher == "srun") {
    const char* mpi = std::getenv("MPAPIC_SRUN_MPI");
    return {"srun", "--mpi=" + std::string(mpi && *mpi ? mpi : "pmix"), "--ntasks", std::to_string(np), "--kill-on-bad-exit=1"};
  }
  if (launcher != "mpirun")
    throw FoamRunError("MPAPIC_FOAM_LAUNCHER=" + launcher + ": expected mpirun or srun");
  std::vector<std::string> argv{"mpirun"};
  if (::geteuid() == 0) argv.push_back("--allow-run-as-root");  // Open MPI refuses root without it
  argv.insert(argv.end(), {"--oversubscribe", "-np", std::to_string(np)});
  return argv;
}

StepTiming run_step(const FoamCase& fc, const FoamStep& step, double end_time, double max_courant,
                    const std::function<void(const SolverProgress&, double)>& on_progress) {
  const fs::path log = fc.dir / ("log." + step.log);
  std::vector<std::string> argv;
  if (step.parallel) argv = parallel_launcher(fc.options.np);
  argv.push_back(step.utility);
  argv.insert(argv.end(), step.args.begin(), step.args.end());
  if (step.parallel) argv.push_back("-parallel");
  std::string project = foam_project_dir();

  auto start = std::chrono::steady_clock::now();
  // Own process group (so a stop reaches mpirun's ranks), cwd = case, output to the log.
  ChildSpec spec;
  spec.argv = argv;
  spec.cwd = fc.dir;
  spec.log = log;
  spec.truncate_log = true;
  spec.own_process_group = true;
  spec.env = {{"WM_PROJECT_DIR", project}, {"PWD", fs::absolute(fc.dir).string()}};  // OpenFOAM warns when PWD is not the cwd
  ChildProcess child(std::move(spec));

  const bool solver = step.utility == fc.solver;
  SolverProgress progress;
  std::ifstream follow;
  std::string pending;
  std::string failure;
  ChildResult result;
  auto last_report = start;
  while (true) {
    const std::optional<ChildResult> ended = child.poll(std::chrono::milliseconds(0));
    if (ended) result = *ended;
    if (solver) {
      if (!follow.is_open()) follow.open(log);
      if (follow.is_open()) {
        char buf[65536];
        while (follow.read(buf, sizeof buf) || follow.gcount() > 0) pending.append(buf, static_cast<std::size_t>(follow.gcount()));
        follow.clear();
        auto cut = pending.rfind('\n');
        if (cut != std::string::npos) {
          parse_solver_log(pending.substr(0, cut + 1), progress);
          pending.erase(0, cut + 1);
        }
      }
      // Divergence: NaN, or a Courant number far past the limit the time step keeps.
      if (!ended && (progress.nan || progress.courant_max > 100 * max_courant)) {
        failure = progress.nan ? "the solution diverged (NaN in the solver log)"
                               : "the solution diverged (Courant number " + number_text(progress.courant_max) + ")";
        child.terminate(SIGTERM);
        result = child.wait();
        break;
      }
      auto now = std::chrono::steady_clock::now();
      if (on_progress && (now - last_report > std::chrono::seconds(1) || ended)) {
        on_progress(progress, std::chrono::duration<double>(now - start).count());
        last_report = now;
      }
    }
    if (ended) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(solver ? 250 : 50));
  }
  double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::string text = read_file(log);
  if (solver && failure.empty()) {
    // The solver may have crashed (SIGFPE) between two polls: read the log to its end.
    SolverProgress whole;
    parse_solver_log(text, whole);
    if (whole.nan || whole.courant_max > 100 * max_courant)
      failure = whole.nan ? "the solution diverged (NaN in the solver log at t = " + number_text(whole.time) + ")"
                          : "the solution diverged (Courant number " + number_text(whole.courant_max) + " at t = " + number_text(whole.time) + ")";
  }
  if (failure.empty()) {
    if (text.find("FOAM FATAL") != std::string::npos) failure = step.utility + " stopped with a FOAM FATAL ERROR";
    else if (result.signal) failure = step.utility + " was killed by signal " + std::to_string(result.signal);
    else if (result.exit_code == 127 && text.find("cannot start") != std::string::npos) failure = "cannot run " + argv[0];
    else if (result.exit_code != 0) failure = step.utility + " exited with status " + std::to_string(result.exit_code);
    else if (step.utility == "checkMesh" && text.find("Failed ") != std::string::npos) failure = "checkMesh found a bad mesh";
    else if (solver && progress.time < end_time * (1 - 1e-9) - 1e-12)
      failure = step.utility + " ended at t = " + number_text(progress.time) + " before time.end = " + number_text(end_time);
  }
  if (!failure.empty())
    throw FoamRunError(failure + "\n  log: " + log.string() + ", last lines:\n" + tail_lines(log, 25));
  return {step.log, wall};
}

FoamFieldValues mesh_centres(const FoamCase& fc) {
  fs::create_directories(fc.dir / "0");
  FoamStep st{"postProcess", {"-func", "writeCellCentres", "-time", "0"}, "writeCellCentres"};
  run_step(fc, st, 0, 1, nullptr);
  FoamFieldValues c = read_foam_field(fc.dir / "0/C");
  fs::remove_all(fc.dir / "0");
  return c;
}

std::string foam_version(const fs::path& log) {
  // ESI banners: "| Version:  v1912 |" (empty in Debian's build) and "Build  : OPENFOAM=1912 patch=200626".
  std::ifstream in(log);
  std::string version, build;
  for (std::string line; std::getline(in, line);) {
    if (auto at = line.find("Version:"); at != std::string::npos && version.empty()) {
      std::stringstream s(line.substr(at + 8));
      std::string v;
      s >> v;
      if (!v.empty() && v != "|") version = v;
    }
    if (line.rfind("Build", 0) == 0 && build.empty()) {
      auto at = line.find("OPENFOAM=");
      if (at != std::string::npos) {
        std::stringstream s(line.substr(at + 9));
        std::string number, patch;
        s >> number >> patch;
        build = "v" + number + (patch.rfind("patch=", 0) == 0 ? " (patch " + patch.substr(6) + ")" : "");
      } else {
        build = line.substr(line.find(':') + 1);
        build.erase(0, build.find_first_not_of(' '));
      }
    }
  }
  return version.empty() ? build : version;
}

std::size_t write_forces_csv(const Case& c, const FoamCase& fc) {
  if (c.obstacles.empty()) return 0;
  const int dim = c.domain.dim;
  // time -> the forces.csv values of every obstacle, in order
  std::map<double, std::vector<double>> rows;
  for (std::size_t o = 0; o < c.obstacles.size(); ++o) {
    const auto& ob = c.obstacles[o];
    Table t = read_dat(post_file(fc, "forces_" + ob.name, "force.dat"));
    // v1912 force.dat: Time total_x total_y total_z pressure_x ... viscous_x ...
    std::size_t total = 0;
    for (std::size_t i = 0; i < t.header.size(); ++i)
      if (t.header[i] == "total_x") total = i;
    if (total == 0) throw FoamRunError("unexpected header in force.dat of forces_" + ob.name + " (no total_x column)");
    // Forces per unit depth in 2D: the slab is one cell thick.
    const double depth = dim == 2 ? fc.mesh.thickness : 1.0;
    for (auto& r : t.rows) {
      if (r.size() < total + 3) continue;
      auto& row = rows[r[0]];
      row.resize(o * (dim + 2));  // an obstacle missing at this time leaves the row short: dropped below
      append_force_values(row, c, ob, {r[total] / depth, r[total + 1] / depth, r[total + 2] / depth});
    }
  }
  std::string text = forces_csv_head(c, forces_csv_columns(c));
  std::size_t n = 0;
  const std::size_t width = c.obstacles.size() * (dim + 2);
  for (auto& [time, row] : rows) {
    if (row.size() != width) continue;
    text += csv_row_line(time, row);
    ++n;
  }
  write_text_file(fc.dir / "forces.csv", text);
  return n;
}

std::size_t write_probes_csv(const Case& c, const FoamCase& fc) {
  if (c.probes.empty()) return 0;
  const int dim = c.domain.dim;
  Table U = read_dat(post_file(fc, "probes", "U"));
  Table p = read_dat(post_file(fc, "probes", "p"));
  const std::size_t np = c.probes.size();
  std::map<double, std::vector<double>> pressure;
  for (auto& r : p.rows)
    if (r.size() == np + 1) pressure[r[0]] = std::vector<double>(r.begin() + 1, r.end());
  std::string text = csv_header_line(probes_csv_columns(c, false));
  std::size_t n = 0;
  for (auto& r : U.rows) {
    if (r.size() != 1 + 3 * np) continue;
    auto it = pressure.find(r[0]);
    if (it == pressure.end()) continue;
    // Pressure: OpenFOAM's p is kinematic (p / rho); the solver writes the same.
    std::vector<double> row;
    for (std::size_t i = 0; i < np; ++i) {
      for (int a = 0; a < dim; ++a) row.push_back(r[1 + 3 * i + a]);
      row.push_back(it->second[i]);
    }
    text += csv_row_line(r[0], row);
    ++n;
  }
  write_text_file(fc.dir / "probes.csv", text);
  return n;
}

}  // namespace mpapic::openfoam

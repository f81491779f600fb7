// mpapic pair CASE.toml --nu-t 0,0.01,0.02 --out RUN: the OpenFOAM reference (reused when
// unchanged), one APIC run per parameter set, compare, report. Every sub-step runs as a
// child `mpapic STEP ...` (the same executable), so a blow-up or crash of one run ends only
// that run; the batch goes on, and the summary, RUN/pair.json, the report and the exit
// code (1) say which one failed. Exit 2: bad input (nothing was run).
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "compare/report/child_process.hpp"
#include "compare/report/pair_plan.hpp"
#include "data_formats/case_file.hpp"
#include "data_formats/file_write.hpp"
#include "data_formats/provenance.hpp"
#include "openfoam_cases/foam_run.hpp"

namespace mpapic::apps {

namespace fs = std::filesystem;

namespace {

struct Options {
  std::string case_file, out, model, mesh;
  std::vector<std::string> nu_t{"0", "0.01", "0.02"}, theta, overrides;
  int np = 0;
  bool quiet = false, rerun_foam = false, no_report = false;
};

std::string clock_text(double seconds) {
  const int s = static_cast<int>(seconds);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02d:%02d:%02d", s / 3600, s / 60 % 60, s % 60);
  return buf;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// What the exit code of a sub-step means (the run and foam contracts: 2 bad input, 3 blow-up).
std::string failure_text(const ChildResult& r) {
  if (r.signal) return r.describe();
  if (r.exit_code == 2) return "exit 2 (bad input)";
  if (r.exit_code == 3) return "exit 3 (blow-up)";
  return r.describe();
}

std::string child_executable();

// An exclusive lock on RUN/.mpapic_pair.lock for the batch's lifetime (released by the
// kernel when the process ends, even on kill -9): two batches would overwrite each other's
// logs, pair.json and runs.
class BatchLock {
 public:
  explicit BatchLock(const fs::path& run) {
    const fs::path f = run / ".mpapic_pair.lock";
    fd_ = ::open(f.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw CaseError(f.string() + ": cannot create the batch lock");
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      throw CaseError(run.string() + ": another mpapic pair is running into this --out; wait for it or choose another");
    }
  }
  ~BatchLock() { ::close(fd_); }
  BatchLock(const BatchLock&) = delete;
  BatchLock& operator=(const BatchLock&) = delete;

 private:
  int fd_ = -1;
};

class Batch {
 public:
  Batch(const Options& o, fs::path run) : opt_(o), run_(std::move(run)), start_(std::chrono::steady_clock::now()) {}

  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  // Runs one step as a child; its lines go to RUN/logs/NAME.log and, prefixed, to stdout.
  nlohmann::json& step(const std::string& name, const std::string& kind, std::vector<std::string> args,
                       int index, int count) {
    args.insert(args.begin(), child_executable());
    nlohmann::json& s = add(name, kind);
    s["command"] = args;
    s["log"] = "logs/" + name + ".log";
    const std::string head = "[pair " + std::to_string(index) + "/" + std::to_string(count) + " " + name + "]";
    std::cout << head << " " << clock_text(elapsed()) << " start: " << join(args) << "\n" << std::flush;
    const fs::path log = run_ / "logs" / (name + ".log");
    fs::remove(log);
    const double t0 = elapsed();
    const ChildResult r = run_child(args, log, [&](const std::string& line) {
      if (!opt_.quiet) std::cout << head << " " << clock_text(elapsed()) << " " << line << "\n" << std::flush;
    });
    s["seconds"] = r.seconds;
    s["exit_code"] = r.exit_code;
    s["status"] = r.ok() ? "ok" : "failed";
    if (!r.ok()) s["failure"] = failure_text(r);
    std::cout << head << " " << clock_text(elapsed()) << " "
              << (r.ok() ? "done" : "FAILED: " + failure_text(r) + ", see " + log.string()) << " after "
              << clock_text(elapsed() - t0) << "\n" << std::flush;
    save();
    return s;
  }

  nlohmann::json& add(const std::string& name, const std::string& kind) {
    doc_["steps"].push_back({{"name", name}, {"kind", kind}, {"status", "running"}});
    save();
    return doc_["steps"].back();
  }

  void save() {
    doc_["elapsed_seconds"] = elapsed();
    write_text_file(run_ / "pair.json", doc_.dump(2) + "\n");  // whole or not at all: the report reads it
  }

  static std::string join(const std::vector<std::string>& args) {
    std::string s;
    for (const auto& a : args) s += (s.empty() ? "" : " ") + a;
    return s;
  }

  nlohmann::json doc_ = nlohmann::json::object();

 private:
  const Options& opt_;
  fs::path run_;
  std::chrono::steady_clock::time_point start_;
};

// The sub-steps run this same executable. MPAPIC_CHILD_EXECUTABLE replaces it, so the
// integration test can stand in for foam/run/compare with a script that fails on purpose.
std::string child_executable() {
  if (const char* p = std::getenv("MPAPIC_CHILD_EXECUTABLE"); p && *p) return p;
  return self_executable().string();
}

std::string mesh_name(FoamMesh m) { return m == FoamMesh::bodyfitted ? "bodyfitted" : "matched"; }

int run_pair(const Options& opt, const std::vector<std::string>& argv_text) {
  // Validate everything before running anything: the case, each run's overrides, options.
  std::vector<std::string> batch_sets = opt.overrides;
  if (!opt.model.empty()) {
    if (opt.model != "graphics" && opt.model != "eringen")
      throw CaseError("--model: expected graphics or eringen, got \"" + opt.model + "\"");
    batch_sets.push_back("micropolar.model=" + opt.model);
  }
  if (!opt.mesh.empty() && opt.mesh != "matched" && opt.mesh != "bodyfitted")
    throw CaseError("--mesh: expected matched or bodyfitted, got \"" + opt.mesh + "\"");
  if (opt.np < 0) throw CaseError("--np: expected an integer >= 1");
  const Case base = load_case(opt.case_file, batch_sets);
  const auto runs = plan_runs(opt.nu_t, opt.theta);
  for (const auto& r : runs) {
    auto sets = batch_sets;
    sets.insert(sets.end(), r.overrides.begin(), r.overrides.end());
    load_case(opt.case_file, sets);  // throws on a bad value for this run
  }
  const std::string mesh = opt.mesh.empty() ? mesh_name(base.openfoam.mesh) : opt.mesh;
  const int np = opt.np > 0 ? opt.np : base.openfoam.np;

  const fs::path run = opt.out;
  if (const std::string why = openfoam::foam_path_problem(run / "openfoam"); !why.empty())
    throw CaseError(opt.out + ": --out: OpenFOAM cannot run in this path (" + why +
                    "); choose a path of letters, digits and . _ - / only");
  fs::create_directories(run / "logs");
  const BatchLock lock(run);  // a second pair into the same --out is refused, not mixed in
  // The resolved case (batch overrides applied) for compare, so it sees what the runs saw.
  write_text_file(run / "case.toml", "# " + opt.case_file + " resolved by mpapic pair\n" + base.resolved_toml + "\n");
  Batch batch(opt, run);
  batch.doc_["case"] = fs::absolute(opt.case_file).lexically_normal().string();
  batch.doc_["case_name"] = base.name;
  batch.doc_["overrides"] = batch_sets;
  batch.doc_["command"] = Batch::join(argv_text);
  batch.doc_["started"] = utc_timestamp();
  batch.doc_["steps"] = nlohmann::json::array();
  batch.doc_["runs"] = nlohmann::json::array();
  for (const auto& r : runs)
    batch.doc_["runs"].push_back({{"label", r.label}, {"nu_t", r.nu_t}, {"theta", r.theta.empty() ? nlohmann::json(base.micropolar.theta) : nlohmann::json(r.theta)}, {"overrides", r.overrides}});
  const int count = static_cast<int>(runs.size()) + 3;
  int index = 0;
  std::vector<std::string> failed;

  // 1. The OpenFOAM reference, reused when its key (case minus APIC-only tables, mesh, np) matches.
  const fs::path foam_dir = run / "openfoam";
  const fs::path key_file = foam_dir / ".mpapic_hash";
  const std::string key = foam_reference_key(base, mesh, np);
  bool foam_ok = false;
  ++index;
  if (!opt.rerun_foam && fs::exists(foam_dir / "foam_run.json") && fs::exists(key_file) &&
      read_text(key_file).substr(0, key.size()) == key) {
    nlohmann::json& s = batch.add("openfoam", "foam");
    s["status"] = "reused";
    s["key"] = key;
    batch.save();
    std::cout << "[pair " << index << "/" << count << " openfoam] reused: " << foam_dir.string()
              << " was made from the same case and OpenFOAM options (key " << key << ")\n";
    foam_ok = true;
  } else {
    std::error_code ec;
    fs::remove(key_file, ec);
    std::vector<std::string> args{"foam", opt.case_file, "--out", run.string(), "--mesh", mesh};
    if (opt.np > 0) args.insert(args.end(), {"--np", std::to_string(opt.np)});
    for (const auto& s : batch_sets) args.insert(args.end(), {"--set", s});
    if (opt.quiet) args.push_back("--quiet");
    nlohmann::json& s = batch.step("openfoam", "foam", args, index, count);
    s["key"] = key;
    foam_ok = s["status"] == "ok";
    if (foam_ok) {
      write_text_file(foam_dir / ".mpapic_hash_input.toml", foam_reference_text(base, mesh, np));
      write_text_file(key_file, key + "\n");  // last: its presence says the reference is complete
    } else {
      failed.push_back("openfoam");
    }
    batch.save();
  }

  // 2. One APIC run per parameter set; a stale directory from an earlier batch is replaced.
  std::vector<std::string> done;
  for (const auto& r : runs) {
    ++index;
    const fs::path dir = run / r.label;
    fs::remove_all(dir);
    std::vector<std::string> args{"run", opt.case_file, "--out", dir.string()};
    auto sets = batch_sets;
    sets.insert(sets.end(), r.overrides.begin(), r.overrides.end());
    for (const auto& s : sets) args.insert(args.end(), {"--set", s});
    if (opt.quiet) args.push_back("--quiet");
    nlohmann::json& s = batch.step(r.label, "apic", args, index, count);
    if (s["status"] == "ok") done.push_back(r.label);
    else failed.push_back(r.label);
  }

  // 3. Compare the runs that finished against the reference.
  ++index;
  bool compared = false;
  if (foam_ok && !done.empty()) {
    fs::remove_all(run / "compare");
    std::vector<std::string> args{"compare", "--ref", foam_dir.string()};
    for (const auto& l : done) args.insert(args.end(), {"--test", (run / l).string()});
    args.insert(args.end(), {"--out", (run / "compare").string(), "--case", (run / "case.toml").string()});
    compared = batch.step("compare", "compare", args, index, count)["status"] == "ok";
    if (!compared) failed.push_back("compare");
  } else {
    nlohmann::json& s = batch.add("compare", "compare");
    s["status"] = "skipped";
    s["failure"] = foam_ok ? "no APIC run finished" : "no OpenFOAM reference";
    std::cout << "[pair " << index << "/" << count << " compare] skipped: "
              << s["failure"].get<std::string>() << "\n";
  }
  batch.doc_["failed"] = failed;
  batch.doc_["finished"] = utc_timestamp();
  batch.save();

  // 4. The report (it reads pair.json, so it names the failed runs too).
  ++index;
  bool reported = false;
  if (!opt.no_report && compared) {
    reported = batch.step("report", "report", {"report", run.string()}, index, count)["status"] == "ok";
    if (!reported) failed.push_back("report");
    batch.doc_["failed"] = failed;
    batch.save();
  }

  std::cout << "\n[pair] finished in " << clock_text(batch.elapsed()) << "\n";
  for (const auto& s : batch.doc_["steps"]) {
    std::printf("  %-24s %-8s %10s  %s\n", s["name"].get<std::string>().c_str(),
                s["status"].get<std::string>().c_str(),
                s.contains("seconds") ? clock_text(s["seconds"].get<double>()).c_str() : "",
                s.value("failure", std::string()).c_str());
  }
  if (reported) std::cout << "[pair] report: " << fs::absolute(run / "report" / "index.html").lexically_normal().string() << "\n";
  if (!failed.empty()) {
    std::string list;
    for (const auto& f : failed) list += (list.empty() ? "" : ", ") + f;
    std::cout << "[pair] FAILED: " << list << " (logs in " << (run / "logs").string() << ")\n";
    return 1;
  }
  return 0;
}

}  // namespace

void add_pair_command(CLI::App& app) {
  auto opt = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "pair", "OpenFOAM reference + one APIC run per nu_t (and theta) + compare + report");
  cmd->add_option("CASE", opt->case_file, "case file (TOML)")->required();
  cmd->add_option("--out", opt->out, "run directory: RUN/openfoam, RUN/apic_nut<V>, RUN/compare, RUN/report")->required();
  cmd->add_option("--nu-t", opt->nu_t, "micropolar nu_t values, one APIC run each (default 0,0.01,0.02)")
      ->delimiter(',');
  cmd->add_option("--theta", opt->theta, "microinertia values (default: the case's); several sweep too")
      ->delimiter(',');
  cmd->add_option("--model", opt->model, "micropolar model: graphics | eringen (default: the case's)");
  cmd->add_option("--mesh", opt->mesh, "OpenFOAM mesh: matched | bodyfitted (default: the case's)");
  cmd->add_option("--np", opt->np, "MPI ranks for OpenFOAM (default: the case's)");
  cmd->add_option("--set", opt->overrides, "override a case key for every run: --set time.end=1");
  cmd->add_flag("--rerun-foam", opt->rerun_foam, "run OpenFOAM even when the reference could be reused");
  cmd->add_flag("--no-report", opt->no_report, "stop after compare");
  cmd->add_flag("--quiet", opt->quiet, "only step lines, no per-run progress (full output stays in RUN/logs)");
  cmd->callback([opt, &app] {
    int code = 2;
    try {
      std::vector<std::string> argv_text{"mpapic", "pair", opt->case_file, "--out", opt->out};
      for (const auto& s : opt->overrides) argv_text.insert(argv_text.end(), {"--set", s});
      std::string nus;
      for (const auto& v : opt->nu_t) nus += (nus.empty() ? "" : ",") + v;
      argv_text.insert(argv_text.end(), {"--nu-t", nus});
      code = run_pair(*opt, argv_text);
    } catch (const CaseError& e) {
      std::cerr << "error: " << e.what() << "\n";
      code = 2;
    } catch (const fs::filesystem_error& e) {
      std::cerr << "error: " << e.what() << "\n";
      code = 2;
    }
    (void)app;
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace mpapic::apps

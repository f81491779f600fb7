#include "batch/plan.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "data_formats/file_write.hpp"
#include "data_formats/provenance.hpp"
#include "openfoam_cases/foam_run.hpp"

namespace mpapic::batch {

namespace fs = std::filesystem;

namespace {

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string mesh_name(FoamMesh m) { return m == FoamMesh::bodyfitted ? "bodyfitted" : "matched"; }

}  // namespace

std::string kind_name(StepKind k) {
  switch (k) {
    case StepKind::foam: return "foam";
    case StepKind::apic: return "apic";
    case StepKind::compare: return "compare";
    case StepKind::report: return "report";
  }
  return "?";
}

std::string clock_text(double seconds) {
  const int s = static_cast<int>(seconds);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02d:%02d:%02d", s / 3600, s / 60 % 60, s % 60);
  return buf;
}

std::string failure_text(int exit_code, int signal, const std::string& describe) {
  if (signal) return describe;
  if (exit_code == 2) return "exit 2 (bad input)";
  if (exit_code == 3) return "exit 3 (blow-up)";
  if (exit_code == 4) return "exit 4 (interrupted; checkpoint written, `mpapic run ... --restart` continues)";
  return describe;
}

const PlanStep* PairPlan::find(const std::string& name) const {
  for (const auto& s : steps)
    if (s.name == name) return &s;
  return nullptr;
}

PairPlan plan_pair(const PairRequest& rq) {
  PairPlan p;
  p.case_file = rq.case_file;
  p.run = rq.out;
  p.quiet = rq.quiet;
  p.report = !rq.no_report;
  p.command = rq.command;
  p.batch_sets = rq.overrides;
  if (!rq.model.empty()) {
    if (rq.model != "graphics" && rq.model != "eringen")
      throw CaseError("--model: expected graphics or eringen, got \"" + rq.model + "\"");
    p.batch_sets.push_back("micropolar.model=" + rq.model);
  }
  if (!rq.mesh.empty() && rq.mesh != "matched" && rq.mesh != "bodyfitted")
    throw CaseError("--mesh: expected matched or bodyfitted, got \"" + rq.mesh + "\"");
  if (rq.np < 0) throw CaseError("--np: expected an integer >= 1");
  p.base = load_case(rq.case_file, p.batch_sets);
  p.runs = plan_runs(rq.nu_t, rq.theta);
  for (const auto& r : p.runs) {
    auto sets = p.batch_sets;
    sets.insert(sets.end(), r.overrides.begin(), r.overrides.end());
    load_case(rq.case_file, sets);  // throws on a bad value for this run
  }
  p.mesh = rq.mesh.empty() ? mesh_name(p.base.openfoam.mesh) : rq.mesh;
  p.np = rq.np > 0 ? rq.np : p.base.openfoam.np;
  if (const std::string why = openfoam::foam_path_problem(p.run / "openfoam"); !why.empty())
    throw CaseError(rq.out + ": --out: OpenFOAM cannot run in this path (" + why +
                    "); choose a path of letters, digits and . _ - / only");

  // 1. The OpenFOAM reference, reused when its key (case minus APIC-only tables, mesh, np) matches.
  const fs::path foam_dir = p.run / "openfoam";
  p.foam_key = foam_reference_key(p.base, p.mesh, p.np);
  const fs::path key_file = foam_dir / ".mpapic_hash";
  p.reuse_foam = !rq.rerun_foam && fs::exists(foam_dir / "foam_run.json") && fs::exists(key_file) &&
                 read_text(key_file).substr(0, p.foam_key.size()) == p.foam_key;
  if (!p.reuse_foam) {
    PlanStep s{"openfoam", StepKind::foam, {"foam", rq.case_file, "--out", p.run.string(), "--mesh", p.mesh}, {}, p.np};
    if (rq.np > 0) s.args.insert(s.args.end(), {"--np", std::to_string(rq.np)});
    for (const auto& v : p.batch_sets) s.args.insert(s.args.end(), {"--set", v});
    if (rq.quiet) s.args.push_back("--quiet");
    p.steps.push_back(std::move(s));
  }
  // 2. One APIC run per parameter set: independent of each other and of OpenFOAM.
  std::vector<std::string> runs_and_foam;
  if (!p.reuse_foam) runs_and_foam.push_back("openfoam");
  for (const auto& r : p.runs) {
    PlanStep s{r.label, StepKind::apic, {"run", rq.case_file, "--out", (p.run / r.label).string()}, {}, 1};
    auto sets = p.batch_sets;
    sets.insert(sets.end(), r.overrides.begin(), r.overrides.end());
    for (const auto& v : sets) s.args.insert(s.args.end(), {"--set", v});
    if (rq.quiet) s.args.push_back("--quiet");
    runs_and_foam.push_back(r.label);
    p.steps.push_back(std::move(s));
  }
  // 3. compare after all of them (it takes the runs that finished), 4. report after compare.
  p.steps.push_back({"compare", StepKind::compare, {}, runs_and_foam, 1});
  if (p.report) p.steps.push_back({"report", StepKind::report, {"report", p.run.string()}, {"compare"}, 1});
  return p;
}

std::vector<std::string> compare_args(const PairPlan& plan, const std::vector<std::string>& finished_runs) {
  std::vector<std::string> args{"compare", "--ref", (plan.run / "openfoam").string()};
  for (const auto& l : finished_runs) args.insert(args.end(), {"--test", (plan.run / l).string()});
  args.insert(args.end(), {"--out", (plan.run / "compare").string(), "--case", (plan.run / "case.toml").string()});
  return args;
}

RunFolderLock::RunFolderLock(const fs::path& run) {
  const fs::path f = run / ".mpapic_pair.lock";
  fd_ = ::open(f.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw CaseError(f.string() + ": cannot create the batch lock");
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    throw CaseError(run.string() + ": another mpapic pair is running into this --out; wait for it or choose another");
  }
}

RunFolderLock::~RunFolderLock() { ::close(fd_); }

void prepare_run_folder(const PairPlan& plan) {
  fs::create_directories(plan.run / "logs");
  // The resolved case (batch overrides applied) for compare, so it sees what the runs saw.
  write_text_file(plan.run / "case.toml",
                  "# " + plan.case_file + " resolved by mpapic pair\n" + plan.base.resolved_toml + "\n");
  if (!plan.reuse_foam) {
    std::error_code ec;
    fs::remove(plan.run / "openfoam" / ".mpapic_hash", ec);
  }
}

void record_foam_key(const PairPlan& plan) {
  const fs::path dir = plan.run / "openfoam";
  write_text_file(dir / ".mpapic_hash_input.toml", foam_reference_text(plan.base, plan.mesh, plan.np));
  write_text_file(dir / ".mpapic_hash", plan.foam_key + "\n");  // last: its presence says the reference is complete
}

PairRecord::PairRecord(const PairPlan& plan) : file_(plan.run / "pair.json") {
  doc["case"] = fs::absolute(plan.case_file).lexically_normal().string();
  doc["case_name"] = plan.base.name;
  doc["overrides"] = plan.batch_sets;
  std::string cmd;
  for (const auto& a : plan.command) cmd += (cmd.empty() ? "" : " ") + a;
  doc["command"] = cmd;
  doc["started"] = utc_timestamp();
  doc["steps"] = nlohmann::json::array();
  doc["runs"] = nlohmann::json::array();
  for (const auto& r : plan.runs)
    doc["runs"].push_back({{"label", r.label},
                           {"nu_t", r.nu_t},
                           {"theta", r.theta.empty() ? nlohmann::json(plan.base.micropolar.theta) : nlohmann::json(r.theta)},
                           {"overrides", r.overrides}});
}

nlohmann::json& PairRecord::add(const std::string& name, const std::string& kind, const std::string& status) {
  doc["steps"].push_back({{"name", name}, {"kind", kind}, {"status", status}});
  save();
  return doc["steps"].back();
}

nlohmann::json& PairRecord::step(const std::string& name) {
  for (auto& s : doc["steps"])
    if (s["name"] == name) return s;
  return add(name, "?", "running");
}

void PairRecord::finish(const std::vector<std::string>& failed) {
  doc["failed"] = failed;
  doc["finished"] = utc_timestamp();
  save();
}

void PairRecord::save() { write_text_file(file_, doc.dump(2) + "\n"); }  // whole or not at all: the report reads it

}  // namespace mpapic::batch

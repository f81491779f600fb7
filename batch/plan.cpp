#include "batch/plan.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "data_formats/exit_code.hpp"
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
  const auto code = static_cast<ExitCode>(exit_code);
  if (code == ExitCode::bad_input || code == ExitCode::blow_up)
    return "exit " + std::to_string(exit_code) + " (" + exit_code_name(exit_code) + ")";
  if (code == ExitCode::interrupted)
    return "exit " + std::to_string(exit_code) + " (" + exit_code_name(exit_code) +
           "; checkpoint written, `mpapic run ... --restart` continues)";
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
  p.provenance = provenance_block();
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

nlohmann::json plan_to_json(const PairPlan& p) {
  nlohmann::json j;
  j["run"] = p.run.string();
  j["case_file"] = p.case_file;
  j["batch_sets"] = p.batch_sets;
  j["mesh"] = p.mesh;
  j["foam_key"] = p.foam_key;
  j["np"] = p.np;
  j["reuse_foam"] = p.reuse_foam;
  j["quiet"] = p.quiet;
  j["report"] = p.report;
  j["provenance"] = p.provenance;
  j["runs"] = nlohmann::json::array();
  for (const auto& r : p.runs)
    j["runs"].push_back({{"label", r.label}, {"nu_t", r.nu_t}, {"theta", r.theta}, {"overrides", r.overrides}});
  j["steps"] = nlohmann::json::array();
  for (const auto& s : p.steps)
    j["steps"].push_back({{"name", s.name}, {"kind", kind_name(s.kind)}, {"args", s.args}, {"after", s.after}, {"ranks", s.ranks}});
  return j;
}

PairPlan plan_from_json(const nlohmann::json& j) {
  PairPlan p;
  p.run = j.at("run").get<std::string>();
  p.case_file = j.at("case_file").get<std::string>();
  p.batch_sets = j.at("batch_sets").get<std::vector<std::string>>();
  p.base = load_case(p.case_file, p.batch_sets);
  p.mesh = j.at("mesh").get<std::string>();
  p.foam_key = j.at("foam_key").get<std::string>();
  p.np = j.at("np").get<int>();
  p.reuse_foam = j.at("reuse_foam").get<bool>();
  p.quiet = j.at("quiet").get<bool>();
  p.report = j.at("report").get<bool>();
  p.provenance = j.at("provenance");
  for (const auto& r : j.at("runs"))
    p.runs.push_back({r.at("label"), r.at("nu_t"), r.at("theta"), r.at("overrides").get<std::vector<std::string>>()});
  for (const auto& s : j.at("steps")) {
    const std::string k = s.at("kind");
    const StepKind kind = k == "foam" ? StepKind::foam : k == "apic" ? StepKind::apic : k == "compare" ? StepKind::compare : StepKind::report;
    p.steps.push_back({s.at("name"), kind, s.at("args").get<std::vector<std::string>>(),
                       s.at("after").get<std::vector<std::string>>(), s.at("ranks").get<int>()});
  }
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
  doc["provenance"] = plan.provenance;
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
  finish_provenance(doc["provenance"]);
  save();
}

void PairRecord::save() { write_text_file(file_, doc.dump(2) + "\n"); }  // whole or not at all: the report reads it

}  // namespace mpapic::batch

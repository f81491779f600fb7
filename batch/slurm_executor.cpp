#include "batch/slurm_executor.hpp"

#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "process/child_process.hpp"
#include "data_formats/exit_code.hpp"
#include "batch/local_executor.hpp"
#include "data_formats/file_write.hpp"

namespace mpapic::batch {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

std::string command_line(const std::vector<std::string>& args) {
  std::string s;
  for (const auto& a : args) s += " " + quote(a);
  return s;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs a Slurm client command; its output lines, or std::runtime_error naming it when it fails.
std::vector<std::string> slurm_command(const std::vector<std::string>& argv) {
  std::vector<std::string> lines;
  const ChildResult r = run_child(argv, {}, [&](const std::string& l) { lines.push_back(l); });
  if (!r.ok()) {
    std::string out;
    for (const auto& l : lines) out += "\n  " + l;
    // A Slurm client that fails is a failed external tool (exit 1), not bad input: jobs may
    // already be queued by the time sbatch refuses one.
    if (r.exit_code == 127)
      throw std::runtime_error(argv[0] + " cannot be started: is Slurm installed (slurm-client) and on PATH?" + out);
    throw std::runtime_error(command_line(argv).substr(1) + ": " + r.describe() + out);
  }
  return lines;
}

// The job script: Slurm options, then each step as `mpapic ARGS > logs/NAME.log`, its exit
// code in logs/NAME.exit (written whole: a reader never sees half a number).
std::string script_head(const PairPlan& plan, const SlurmOptions& o, const std::string& name, const std::string& output) {
  const fs::path run = fs::absolute(plan.run);
  std::ostringstream s;
  s << "#!/bin/bash\n#SBATCH --job-name=mpapic-" << name << "\n#SBATCH --output=" << (run / "logs" / output).string() << "\n";
  if (!o.partition.empty()) s << "#SBATCH --partition=" << o.partition << "\n";
  if (!o.account.empty()) s << "#SBATCH --account=" << o.account << "\n";
  if (!o.time.empty()) s << "#SBATCH --time=" << o.time << "\n";
  s << "# Written by mpapic pair --executor slurm (batch/slurm_executor.cpp).\nset -u\n"
    << "MPAPIC=" << quote((run / "bin" / "mpapic").string()) << "\nLOGS=" << quote((run / "logs").string()) << "\n"
    << "step() {\n  local name=$1; shift\n"
    << "  echo \"slurm job ${SLURM_JOB_ID}${SLURM_ARRAY_TASK_ID:+ array task $SLURM_ARRAY_TASK_ID} on $(hostname -s)\" > \"$LOGS/$name.log\"\n"
    << "  \"$MPAPIC\" \"$@\" >> \"$LOGS/$name.log\" 2>&1\n  local code=$?\n"
    << "  echo $code > \"$LOGS/.$name.exit.tmp\" && mv \"$LOGS/.$name.exit.tmp\" \"$LOGS/$name.exit\"\n  return $code\n}\n";
  return s.str();
}

std::string submit(const fs::path& script, const std::vector<std::string>& extra) {
  std::vector<std::string> argv{"sbatch", "--parsable"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  argv.push_back(script.string());
  const auto lines = slurm_command(argv);
  if (lines.empty()) throw std::runtime_error("sbatch " + script.string() + ": no job id printed");
  const std::string id = lines.back().substr(0, lines.back().find(';'));
  return id;
}

// Exit code a step left in RUN/logs/NAME.exit; -1 when it did not run to the end.
int step_exit(const fs::path& run, const std::string& name) {
  const fs::path f = run / "logs" / (name + ".exit");
  if (!fs::exists(f)) return -1;
  try {
    return std::stoi(read_text(f));
  } catch (const std::exception&) {
    return -1;
  }
}

// Job ids still in the queue, with their state ("PENDING", "RUNNING", ...).
std::map<std::string, std::string> queued(const std::vector<std::string>& ids) {
  std::string list;
  for (const auto& id : ids) list += (list.empty() ? "" : ",") + id;
  std::map<std::string, std::string> q;
  for (const auto& l : slurm_command({"squeue", "-h", "-o", "%i %T", "-j", list})) {
    std::istringstream in(l);
    std::string id, state;
    if (in >> id >> state) q[id] = state;
  }
  return q;
}

json read_jobs(const fs::path& run) {
  const fs::path f = run / "slurm" / "jobs.json";
  if (!fs::exists(f)) throw CaseError(run.string() + ": no slurm/jobs.json (not a run folder of mpapic pair --executor slurm)");
  return json::parse(read_text(f));
}

std::vector<std::string> job_ids(const json& jobs) {
  std::vector<std::string> ids;
  for (const auto& [k, v] : jobs.items()) ids.push_back(v.get<std::string>());
  return ids;
}

}  // namespace

int run_slurm(const PairPlan& plan, const SlurmOptions& o) {
  if (o.cpus_per_task < 0) throw CaseError("--cpus-per-task: expected an integer >= 1");
  fs::create_directories(plan.run / "logs");
  const RunFolderLock lock(plan.run);
  prepare_run_folder(plan);
  const fs::path run = plan.run, dir = run / "slurm";
  fs::create_directories(dir);
  fs::create_directories(run / "bin");
  for (const auto& e : fs::directory_iterator(run / "logs"))
    if (e.path().extension() == ".exit") fs::remove(e.path());
  // The jobs run this build: a copy, made from /proc/self/exe (the file may be gone).
  write_through_temporary(run / "bin" / "mpapic", [](const fs::path& tmp) {
    fs::copy_file("/proc/self/exe", tmp, fs::copy_options::overwrite_existing);
    fs::permissions(tmp, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                             fs::perms::others_read | fs::perms::others_exec);
  });
  write_text_file(dir / "plan.json", plan_to_json(plan).dump(2) + "\n");
  PairRecord rec(plan);
  rec.doc["executor"] = "slurm";
  json jobs = json::object();
  const int cpus = o.cpus_per_task > 0 ? o.cpus_per_task : 1;

  // 1. OpenFOAM: one job with its ranks as tasks; the solver's ranks through srun.
  std::vector<std::string> finish_after;
  if (const PlanStep* foam = plan.find("openfoam")) {
    std::string s = script_head(plan, o, "openfoam", "slurm-openfoam-%j.out");
    s = s.insert(s.find("# Written"), "#SBATCH --ntasks=" + std::to_string(foam->ranks) + "\n#SBATCH --cpus-per-task=1\n");
    s += "export MPAPIC_FOAM_LAUNCHER=srun\nstep openfoam" + command_line(foam->args) + "\n";
    write_text_file(dir / "openfoam.sbatch", s);
    jobs["openfoam"] = submit(dir / "openfoam.sbatch", {});
    finish_after.push_back("afterok:" + jobs["openfoam"].get<std::string>());
  }
  // 2. The APIC runs: one array, task k = run k.
  std::vector<const PlanStep*> apic;
  for (const auto& st : plan.steps)
    if (st.kind == StepKind::apic) apic.push_back(&st);
  if (!apic.empty()) {
    std::string s = script_head(plan, o, "apic", "slurm-apic-%A_%a.out");
    s = s.insert(s.find("# Written"), "#SBATCH --array=0-" + std::to_string(apic.size() - 1) +
                                          "\n#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=" + std::to_string(cpus) + "\n");
    s += "export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}\ncase \"$SLURM_ARRAY_TASK_ID\" in\n";
    for (std::size_t k = 0; k < apic.size(); ++k)
      s += "  " + std::to_string(k) + ") step " + quote(apic[k]->name) + command_line(apic[k]->args) + " ;;\n";
    s += "  *) echo \"no run for array task $SLURM_ARRAY_TASK_ID\"; exit 2 ;;\nesac\n";
    write_text_file(dir / "apic.sbatch", s);
    jobs["apic"] = submit(dir / "apic.sbatch", {});
    finish_after.push_back("afterany:" + jobs["apic"].get<std::string>());
  }
  // 3. compare + report once the reference is there and every run has ended.
  {
    std::string s = script_head(plan, o, "finish", "slurm-finish-%j.out");
    s = s.insert(s.find("# Written"), "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n");
    s += "\"$MPAPIC\" pair --finish " + quote(fs::absolute(run).string()) + "\n";
    write_text_file(dir / "finish.sbatch", s);
    std::string deps;
    for (const auto& d : finish_after) deps += (deps.empty() ? "" : ",") + d;
    std::vector<std::string> extra{"--kill-on-invalid-dep=yes"};
    if (!deps.empty()) extra.push_back("--dependency=" + deps);
    jobs["finish"] = submit(dir / "finish.sbatch", extra);
  }
  write_text_file(dir / "jobs.json", jobs.dump(2) + "\n");
  for (const auto& st : plan.steps) {
    json& s = rec.add(st.name, kind_name(st.kind), "queued");
    s["log"] = "logs/" + st.name + ".log";
    s["job"] = st.kind == StepKind::foam ? jobs["openfoam"] : st.kind == StepKind::apic ? jobs["apic"] : jobs["finish"];
  }
  rec.save();
  std::cout << "[pair] submitted to Slurm:";
  for (const auto& [k, v] : jobs.items()) std::cout << " " << k << " " << v.get<std::string>();
  std::cout << " (scripts in " << dir.string() << ")\n" << std::flush;
  if (o.detach) {
    std::cout << "[pair] detached; `mpapic pair --status " << run.string() << "` shows where it is\n";
    return 0;
  }
  // Wait for the queue to drain, saying when a job changes state.
  const auto ids = job_ids(jobs);
  std::map<std::string, std::string> last;
  const auto start = std::chrono::steady_clock::now();
  for (;;) {
    const auto q = queued(ids);
    for (const auto& [id, state] : q)
      if (last[id] != state)
        std::cout << "[pair] " << clock_text(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count())
                  << " job " << id << " " << state << "\n" << std::flush;
    last = q;
    if (q.empty()) break;
    std::this_thread::sleep_for(std::chrono::seconds(2));
  }
  // The finish job did not run when the reference failed (afterok): finish here.
  const json done = json::parse(read_text(run / "pair.json"), nullptr, false);
  if (done.is_discarded() || !pair_finished(done)) return finish_slurm(run);
  return slurm_status(run);
}

int finish_slurm(const fs::path& run_dir) {
  const PairPlan plan = plan_from_json(json::parse(read_text(run_dir / "slurm" / "plan.json")));
  const fs::path run = plan.run;
  PairRecord rec(plan);
  rec.doc["executor"] = "slurm";
  std::vector<std::string> failed, finished_runs;
  bool foam_ok = plan.reuse_foam;
  if (plan.reuse_foam) rec.add("openfoam", "foam", "reused")["key"] = plan.foam_key;
  for (const auto& st : plan.steps) {
    if (st.kind != StepKind::foam && st.kind != StepKind::apic) continue;
    const int code = step_exit(run, st.name);
    json& s = rec.add(st.name, kind_name(st.kind), code == 0 ? "ok" : "failed");
    s["log"] = "logs/" + st.name + ".log";
    s["exit_code"] = code;
    if (code != 0)
      s["failure"] = code < 0 ? "did not run to its end (Slurm job cancelled, killed or timed out; see logs/slurm-*.out)"
                              : failure_text(code, 0, "exit " + std::to_string(code));
    if (code != 0) failed.push_back(st.name);
    if (code == 0 && st.kind == StepKind::foam) {
      foam_ok = true;
      record_foam_key(plan);
    }
    if (code == 0 && st.kind == StepKind::apic) finished_runs.push_back(st.name);
  }
  auto run_step = [&](const std::string& name, const std::vector<std::string>& args) {
    ChildSpec spec = batch_child(args);
    spec.log = run / "logs" / (name + ".log");
    spec.truncate_log = true;
    spec.on_line = [](const std::string&) {};
    json& s = rec.add(name, name, "running");
    s["command"] = spec.argv;
    s["log"] = "logs/" + name + ".log";
    const ChildResult r = ChildProcess(std::move(spec)).wait();
    s["seconds"] = r.seconds;
    s["exit_code"] = r.exit_code;
    s["status"] = r.ok() ? "ok" : "failed";
    if (!r.ok()) {
      s["failure"] = failure_text(r.exit_code, r.signal, r.describe());
      failed.push_back(name);
    }
    rec.save();
    return r.ok();
  };
  bool compared = false;
  if (foam_ok && !finished_runs.empty()) {
    fs::remove_all(run / "compare");
    compared = run_step("compare", compare_args(plan, finished_runs));
  } else {
    json& s = rec.add("compare", "compare", "skipped");
    s["failure"] = foam_ok ? "no APIC run finished" : "no OpenFOAM reference";
  }
  rec.doc["failed"] = failed;  // the report reads pair.json: it names the failed runs too
  rec.save();
  if (plan.report && compared) run_step("report", {"report", run.string()});
  rec.finish(failed);
  return slurm_status(run);
}

int slurm_status(const fs::path& run) {
  const json jobs = read_jobs(run);
  const auto q = queued(job_ids(jobs));
  const json p = json::parse(read_text(run / "pair.json"), nullptr, false);
  if (p.is_discarded()) throw CaseError((run / "pair.json").string() + ": not JSON");
  const bool finished = pair_finished(p);
  std::cout << "[pair] " << run.string() << ": " << (finished ? "finished" : q.empty() ? "ended without its finish job" : "in Slurm") << "\n";
  for (const auto& [id, state] : q) std::cout << "  job " << id << " " << state << "\n";
  for (const auto& s : p["steps"]) {
    std::string status = s.value("status", std::string("?"));
    if (!finished && status == "queued" && (s["kind"] == "foam" || s["kind"] == "apic")) {
      const int code = step_exit(run, s["name"].get<std::string>());
      if (code >= 0) status = code == 0 ? "ok" : "failed (exit " + std::to_string(code) + ")";
    }
    std::printf("  %-24s %-10s %s\n", s["name"].get<std::string>().c_str(), status.c_str(),
                s.value("failure", std::string()).c_str());
  }
  std::fflush(stdout);
  if (finished && fs::exists(run / "report" / "index.html"))
    std::cout << "[pair] report: " << fs::absolute(run / "report" / "index.html").lexically_normal().string() << "\n";
  if (!finished) return exit_status(q.empty() ? ExitCode::failed : ExitCode::running);
  if (!p["failed"].empty()) {
    std::string list;
    for (const auto& f : p["failed"]) list += (list.empty() ? "" : ", ") + f.get<std::string>();
    std::cout << "[pair] FAILED: " << list << " (logs in " << (run / "logs").string() << ")\n";
    return 1;
  }
  return 0;
}

}  // namespace mpapic::batch

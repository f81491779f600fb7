#include "batch/local_executor.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <thread>

namespace mpapic::batch {

namespace fs = std::filesystem;

ChildSpec batch_child(const std::vector<std::string>& args) {
  if (const char* p = std::getenv("MPAPIC_CHILD_EXECUTABLE"); p && *p) {
    ChildSpec s;
    s.argv.push_back(p);
    s.argv.insert(s.argv.end(), args.begin(), args.end());
    return s;
  }
  return self_child_spec(args);
}

namespace {

std::string join(const std::vector<std::string>& args) {
  std::string s;
  for (const auto& a : args) s += (s.empty() ? "" : " ") + a;
  return s;
}

int shared_threads(const LocalOptions& o) {
  if (o.threads > 0) return o.threads;
  if (const char* env = std::getenv("OMP_NUM_THREADS"); env && std::atoi(env) > 0) return std::atoi(env);
  return std::max(1u, std::thread::hardware_concurrency());
}

}  // namespace

int run_local(const PairPlan& plan, const LocalOptions& o) {
  if (o.jobs < 1) throw CaseError("--jobs: expected an integer >= 1");
  fs::create_directories(plan.run / "logs");
  const RunFolderLock lock(plan.run);  // a second pair into the same --out is refused, not mixed in
  prepare_run_folder(plan);
  PairRecord rec(plan);
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  auto save = [&] {
    rec.doc["elapsed_seconds"] = elapsed();
    rec.save();
  };
  const int count = static_cast<int>(plan.runs.size()) + 3;  // openfoam, the runs, compare, report
  std::map<std::string, int> index;
  index["openfoam"] = 1;
  for (std::size_t k = 0; k < plan.runs.size(); ++k) index[plan.runs[k].label] = static_cast<int>(k) + 2;
  index["compare"] = count - 1;
  index["report"] = count;
  auto head = [&](const std::string& name) {
    return "[pair " + std::to_string(index[name]) + "/" + std::to_string(count) + " " + name + "]";
  };
  if (plan.reuse_foam) {
    nlohmann::json& s = rec.add("openfoam", "foam", "reused");
    s["key"] = plan.foam_key;
    save();
    std::cout << head("openfoam") << " reused: " << (plan.run / "openfoam").string()
              << " was made from the same case and OpenFOAM options (key " << plan.foam_key << ")\n";
  }
  const int threads_each = o.jobs > 1 ? std::max(1, shared_threads(o) / o.jobs) : 0;
  if (threads_each > 0)
    std::cout << "[pair] up to " << o.jobs << " APIC runs side by side, OMP_NUM_THREADS=" << threads_each << " each\n";

  std::map<std::string, bool> ended_ok;  // steps that ended: ok or not
  std::vector<std::string> failed, finished_runs;
  struct Running {
    const PlanStep* step;
    std::unique_ptr<ChildProcess> child;
    double t0;
  };
  std::vector<Running> running;
  std::set<std::string> started;

  // Starts a step (or records why it does not run); false when it cannot start now.
  auto start_step = [&](const PlanStep& st) {
    std::vector<std::string> args = st.args;
    if (st.kind == StepKind::compare) {
      const bool foam_ok = plan.reuse_foam || ended_ok["openfoam"];
      if (!foam_ok || finished_runs.empty()) {
        nlohmann::json& s = rec.add("compare", "compare", "skipped");
        s["failure"] = foam_ok ? "no APIC run finished" : "no OpenFOAM reference";
        std::cout << head("compare") << " skipped: " << s["failure"].get<std::string>() << "\n";
        ended_ok["compare"] = false;
        save();
        return;
      }
      std::vector<std::string> done;
      for (const auto& r : plan.runs)  // plan order, whatever order they ended in
        if (ended_ok.count(r.label) && ended_ok[r.label]) done.push_back(r.label);
      args = compare_args(plan, done);
      fs::remove_all(plan.run / "compare");
    }
    if (st.kind == StepKind::report) {
      if (!ended_ok["compare"]) {
        ended_ok["report"] = false;  // no comparison to report (the summary says why)
        return;
      }
      rec.doc["failed"] = failed;  // the report reads pair.json: it names the failed runs too
    }
    if (st.kind == StepKind::apic) fs::remove_all(plan.run / st.name);  // a stale directory from an earlier batch
    ChildSpec spec = batch_child(args);
    if (st.kind == StepKind::apic && threads_each > 0) spec.env.push_back({"OMP_NUM_THREADS", std::to_string(threads_each)});
    spec.log = plan.run / "logs" / (st.name + ".log");
    spec.truncate_log = true;
    const std::string h = head(st.name);
    spec.on_line = [&, h](const std::string& line) {
      if (!plan.quiet) std::cout << h << " " << clock_text(elapsed()) << " " << line << "\n" << std::flush;
    };
    nlohmann::json& s = rec.add(st.name, kind_name(st.kind), "running");
    s["command"] = spec.argv;
    s["log"] = "logs/" + st.name + ".log";
    if (st.kind == StepKind::foam) s["key"] = plan.foam_key;
    save();
    std::cout << h << " " << clock_text(elapsed()) << " start: " << join(spec.argv) << "\n" << std::flush;
    running.push_back({&st, std::make_unique<ChildProcess>(std::move(spec)), elapsed()});
  };
  auto end_step = [&](Running& r, const ChildResult& res) {
    const PlanStep& st = *r.step;
    nlohmann::json& s = rec.step(st.name);
    s["seconds"] = res.seconds;
    s["exit_code"] = res.exit_code;
    s["status"] = res.ok() ? "ok" : "failed";
    const std::string why = failure_text(res.exit_code, res.signal, res.describe());
    if (!res.ok()) s["failure"] = why;
    ended_ok[st.name] = res.ok();
    if (res.ok() && st.kind == StepKind::apic) finished_runs.push_back(st.name);
    if (res.ok() && st.kind == StepKind::foam) record_foam_key(plan);
    if (!res.ok()) failed.push_back(st.name);
    std::cout << head(st.name) << " " << clock_text(elapsed()) << " "
              << (res.ok() ? "done" : "FAILED: " + why + ", see " + (plan.run / "logs" / (st.name + ".log")).string())
              << " after " << clock_text(elapsed() - r.t0) << "\n" << std::flush;
    save();
  };

  // Steps start in plan order once what they wait for has ended; OpenFOAM, compare and
  // report alone, APIC runs up to `jobs` at a time.
  while (started.size() < plan.steps.size() || !running.empty()) {
    for (const PlanStep& st : plan.steps) {
      if (started.count(st.name)) continue;
      bool ready = true;
      for (const auto& dep : st.after) ready = ready && ended_ok.count(dep);
      const bool alone = st.kind != StepKind::apic;
      const bool room = running.empty() || (!alone && static_cast<int>(running.size()) < o.jobs &&
                                            running.front().step->kind == StepKind::apic);
      if (!ready || !room) break;  // plan order: nothing overtakes a step that waits
      started.insert(st.name);
      start_step(st);
    }
    if (running.empty()) continue;
    std::vector<ChildProcess*> children;
    for (auto& r : running) children.push_back(r.child.get());
    const auto ended = poll_children(children, std::chrono::milliseconds(200));
    for (auto it = ended.rbegin(); it != ended.rend(); ++it) {
      end_step(running[it->first], it->second);
      running.erase(running.begin() + static_cast<long>(it->first));
    }
  }
  rec.doc["elapsed_seconds"] = elapsed();
  rec.finish(failed);

  std::cout << "\n[pair] finished in " << clock_text(elapsed()) << "\n";
  for (const auto& s : rec.doc["steps"]) {
    std::printf("  %-24s %-8s %10s  %s\n", s["name"].get<std::string>().c_str(), s["status"].get<std::string>().c_str(),
                s.contains("seconds") ? clock_text(s["seconds"].get<double>()).c_str() : "",
                s.value("failure", std::string()).c_str());
  }
  std::fflush(stdout);
  if (ended_ok["report"])
    std::cout << "[pair] report: " << fs::absolute(plan.run / "report" / "index.html").lexically_normal().string() << "\n";
  if (!failed.empty()) {
    std::string list;
    for (const auto& f : failed) list += (list.empty() ? "" : ", ") + f;
    std::cout << "[pair] FAILED: " << list << " (logs in " << (plan.run / "logs").string() << ")\n";
    return 1;
  }
  return 0;
}

}  // namespace mpapic::batch

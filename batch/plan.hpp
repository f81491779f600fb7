#pragma once
// The plan of a paired batch (mpapic pair), independent of where it runs: the OpenFOAM
// reference (or its reuse), one APIC run per parameter set, compare, report, each as
// `mpapic STEP ARGS...` with the steps it waits for. Executors (local_executor.hpp,
// slurm_executor.hpp) run it; pair.json (PairRecord) says what happened to each step.

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "batch/pair_plan.hpp"
#include "data_formats/case_file.hpp"

namespace mpapic::batch {

// What `mpapic pair` was asked for (its options).
struct PairRequest {
  std::string case_file, out, model, mesh;
  std::vector<std::string> nu_t{"0", "0.01", "0.02"}, theta, overrides;
  int np = 0;
  bool quiet = false, rerun_foam = false, no_report = false;
};

enum class StepKind { foam, apic, compare, report };

struct PlanStep {
  std::string name;                // "openfoam", "apic_nut0.01", "compare", "report"
  StepKind kind = StepKind::apic;
  std::vector<std::string> args;   // after the executable: {"run", CASE, "--out", ...}
  std::vector<std::string> after;  // steps that must have ended first
  int ranks = 1;                   // OpenFOAM's MPI ranks (foam), else 1
};

struct PairPlan {
  std::filesystem::path run;         // RUN (--out)
  std::string case_file;
  Case base;                         // the case with the batch's --set applied
  std::vector<std::string> batch_sets;
  std::vector<PairRun> runs;
  std::string mesh, foam_key;
  int np = 1;
  bool reuse_foam = false;           // RUN/openfoam was made from the same key: no foam step
  bool quiet = false, report = true;
  std::vector<PlanStep> steps;       // in an order that respects `after`
  // The planning process's provenance block (the user's `mpapic pair ...`), kept in
  // plan.json so that the Slurm finish job's pair.json names the user's command, not its own.
  nlohmann::json provenance;
  const PlanStep* find(const std::string& name) const;
};

// Validates everything (the case, each run's overrides, options) and plans; writes nothing.
// Throws CaseError on bad input.
PairPlan plan_pair(const PairRequest& request);

// The plan as JSON (RUN/slurm/plan.json) and back: a Slurm job or `pair --status` reads
// what the submitting process planned instead of planning again.
nlohmann::json plan_to_json(const PairPlan& plan);
PairPlan plan_from_json(const nlohmann::json& j);

// compare's arguments for the APIC runs that finished (compare gets only those).
std::vector<std::string> compare_args(const PairPlan& plan, const std::vector<std::string>& finished_runs);

// What a step's exit code means (the run and foam contracts: 2 bad input, 3 blow-up, 4 interrupted).
std::string failure_text(int exit_code, int signal, const std::string& describe);

// An exclusive lock on RUN/.mpapic_pair.lock while a batch works in RUN (released by the
// kernel when the process ends, even on kill -9): two batches would overwrite each other's
// logs, pair.json and runs. A second one is refused (CaseError, exit 2).
class RunFolderLock {
 public:
  explicit RunFolderLock(const std::filesystem::path& run);
  ~RunFolderLock();
  RunFolderLock(const RunFolderLock&) = delete;
  RunFolderLock& operator=(const RunFolderLock&) = delete;

 private:
  int fd_ = -1;
};

// The run folder before any step: RUN/logs, the lock, RUN/case.toml (the resolved case for compare).
void prepare_run_folder(const PairPlan& plan);

// After a successful foam step: the key that lets the next batch reuse the reference.
void record_foam_key(const PairPlan& plan);

// RUN/pair.json, rewritten whole (through a temporary) after every change.
// Whether a pair.json's batch has ended (PairRecord::finish stamps its provenance).
inline bool pair_finished(const nlohmann::json& pair) {
  return pair.contains("provenance") && pair["provenance"].contains("finished");
}

class PairRecord {
 public:
  explicit PairRecord(const PairPlan& plan);
  nlohmann::json& add(const std::string& name, const std::string& kind, const std::string& status);
  nlohmann::json& step(const std::string& name);
  void finish(const std::vector<std::string>& failed);
  void save();
  nlohmann::json doc = nlohmann::json::object();

 private:
  std::filesystem::path file_;
};

std::string kind_name(StepKind k);
std::string clock_text(double seconds);  // hh:mm:ss

}  // namespace mpapic::batch

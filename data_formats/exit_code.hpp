#pragma once
// The exit status of every mpapic command: one table, which main.cpp maps exceptions
// onto, the batch executors name a child's status from, and the README's table is checked
// against (test ExitCodes.TheReadmeTableIsThisTable).
#include <string>
#include <vector>

namespace mpapic {

enum class ExitCode : int {
  done = 0,
  failed = 1,       // a write, a child step, a check, an external tool (sbatch, OpenFOAM)
  bad_input = 2,    // a case file, option, path or input file, named in the message
  blow_up = 3,      // NaN, CFL above time.blowup_cfl, a collapsed step; what was written is kept
  interrupted = 4,  // SIGTERM/SIGINT after a checkpoint (or a Slurm task at its time limit)
  running = 5,      // pair --status: the batch is still queued or running in Slurm
};

struct ExitCodeMeaning {
  ExitCode code;
  const char* name;     // a child's status in logs and pair.json: "exit 3 (blow-up)"
  const char* meaning;  // the README's table
};

inline const std::vector<ExitCodeMeaning>& exit_code_meanings() {
  static const std::vector<ExitCodeMeaning> table = {
      {ExitCode::done, "done", "the command did what it was asked"},
      {ExitCode::failed, "failed", "a write, a child step, a check, or an external tool (sbatch, OpenFOAM) failed"},
      {ExitCode::bad_input, "bad input", "a case file, option, path or input file is wrong; the message names it"},
      {ExitCode::blow_up, "blow-up", "NaN, CFL above time.blowup_cfl, or a collapsed step; what was written is kept"},
      {ExitCode::interrupted, "interrupted",
       "`run` stopped by SIGTERM/SIGINT after writing checkpoint.h5; `--restart` continues it"},
      {ExitCode::running, "running", "`pair --status`: the Slurm batch is still queued or running"},
  };
  return table;
}

inline int exit_status(ExitCode c) { return static_cast<int>(c); }

// The table's name of a status, "" for one it does not hold.
inline std::string exit_code_name(int status) {
  for (const auto& row : exit_code_meanings())
    if (exit_status(row.code) == status) return row.name;
  return "";
}

}  // namespace mpapic

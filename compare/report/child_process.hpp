#pragma once
// Child processes for mpapic pair and report: each sub-step runs isolated, so a crash or
// blow-up of one run ends only that child; its output is logged and passed on line by line.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace mpapic {

struct ChildResult {
  int exit_code = -1;  // the child's exit status; 128 + signal when killed by a signal
  int signal = 0;      // the signal that ended it, 0 if it exited
  double seconds = 0;  // wall time
  bool ok() const { return exit_code == 0; }
  std::string describe() const;  // "exit 3" / "killed by signal 11 (Segmentation fault)"
};

// The running executable (/proc/self/exe), to start sub-steps as `mpapic STEP ...`.
std::filesystem::path self_executable();

// Runs argv (argv[0] a path or a name looked up on PATH) with stdout and stderr merged;
// every line (split at '\n' or '\r', so progress bars come through) is appended to `log`
// (when not empty) and handed to `on_line`. Fails (exit_code 127) when it cannot start.
ChildResult run_child(const std::vector<std::string>& argv, const std::filesystem::path& log,
                      const std::function<void(const std::string&)>& on_line);

}  // namespace mpapic

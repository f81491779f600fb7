#pragma once
// Child processes: the one fork/exec of mpapic, used by the OpenFOAM runs (a utility with
// its log file, in its own process group so a stop reaches mpirun's ranks) and by the
// batch (`mpapic STEP ...` children whose output is logged and passed on line by line,
// several at a time with --jobs). A crash or blow-up of a child ends only that child.
// A stop signal to mpapic (SIGTERM, SIGINT, SIGHUP, where their action is the default) is
// passed on to every child still running, to its process group when it has one.

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace mpapic {

struct ChildResult {
  int exit_code = -1;  // the child's exit status; 128 + signal when killed by a signal
  int signal = 0;      // the signal that ended it, 0 if it exited
  double seconds = 0;  // wall time
  bool ok() const { return exit_code == 0; }
  std::string describe() const;  // "exit 3" / "killed by signal 11 (Segmentation fault)"
};

struct ChildSpec {
  std::vector<std::string> argv;  // argv[0]: a path or a name looked up on PATH
  // Executed instead of argv[0] when set (argv[0] stays what the child sees): "/proc/self/exe"
  // runs this very binary even when its file was replaced or deleted since it started.
  std::filesystem::path exec_path;
  std::filesystem::path cwd;                                // empty: the parent's
  std::vector<std::pair<std::string, std::string>> env;  // set in the child
  std::filesystem::path log;       // output (stdout + stderr) appended here; empty: none
  bool truncate_log = false;       // start the log afresh
  bool own_process_group = false;  // terminate() then reaches everything it started
  // With on_line, output goes through a pipe and every line (split at '\n' or '\r', so
  // progress bars come through) is appended to `log` and handed to on_line; without it,
  // the child writes straight into `log` (or /dev/null).
  std::function<void(const std::string&)> on_line;
};

class ChildProcess {
 public:
  // Starts it; a child that cannot start ends at once with exit 127 and says why in its output.
  explicit ChildProcess(ChildSpec spec);
  ~ChildProcess();  // a child still running is killed (SIGKILL to its group) and reaped
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // Reads what output is there (waiting up to `timeout` for some) and reaps the child
  // once it has ended and its output is drained: then the result.
  std::optional<ChildResult> poll(std::chrono::milliseconds timeout);
  ChildResult wait();                  // until it ends
  void terminate(int signal);          // to its process group when it has one
  pid_t pid() const { return pid_; }
  int output_fd() const { return pipe_; }  // -1 without on_line or once drained
  const ChildSpec& spec() const { return spec_; }

 private:
  void emit(const std::string& line);
  bool drain(std::chrono::milliseconds timeout);  // false at end of output
  ChildSpec spec_;
  pid_t pid_ = -1;
  int pipe_ = -1;
  int log_fd_ = -1;
  std::string pending_;
  std::optional<ChildResult> result_;
  std::chrono::steady_clock::time_point start_;
};

// Waits until one of `children` has output or ended (at most `timeout`), passing output
// on; returns the indices of those that ended, with their results.
std::vector<std::pair<std::size_t, ChildResult>> poll_children(const std::vector<ChildProcess*>& children,
                                                              std::chrono::milliseconds timeout);

// Runs a child to its end (ChildSpec with argv, log and on_line).
ChildResult run_child(const std::vector<std::string>& argv, const std::filesystem::path& log,
                      const std::function<void(const std::string&)>& on_line);

// The running executable's path (/proc/self/exe). When the file was relinked or deleted
// after this process started, the kernel names it "PATH (deleted)": the suffix is removed
// and `replaced` set, and children should be started with exec_path = "/proc/self/exe"
// (self_child_spec does) so that a batch runs one build throughout.
std::filesystem::path self_executable(bool* replaced = nullptr);

// A spec for `mpapic ARGS...` as a child of this same binary.
ChildSpec self_child_spec(const std::vector<std::string>& args);

}  // namespace mpapic

#include "process/child_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <mutex>

namespace mpapic {

namespace fs = std::filesystem;

namespace {

// The children alive now, so that a stop signal to mpapic (kill, Ctrl-C, a batch system)
// reaches them: a child in its own process group (OpenFOAM, mpirun) is out of reach of the
// terminal's Ctrl-C and of a kill of mpapic, and kept running after mpapic had ended.
// Slots hold -pgid (own group) or pid; 0 is free. Read by the handler: lock-free atomics.
constexpr int stop_signals[] = {SIGTERM, SIGINT, SIGHUP};
constexpr std::size_t max_live_children = 256;
std::atomic<pid_t> live_children[max_live_children];
struct sigaction previous_action[3];

extern "C" void forward_stop_signal(int sig) {
  for (auto& slot : live_children)
    if (const pid_t target = slot.load()) ::kill(target, sig);
  // Then the default action (installed only over it): mpapic ends by the same signal.
  for (int i = 0; i < 3; ++i)
    if (stop_signals[i] == sig) ::sigaction(sig, &previous_action[i], nullptr), ::raise(sig);
}

// Installed once, for the signals whose action is still the default (an ignored SIGHUP
// under nohup stays ignored; `mpapic run` sets its own while it runs, and starts no children).
void forward_stop_signals_to_children() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (int i = 0; i < 3; ++i) {
      struct sigaction now {};
      ::sigaction(stop_signals[i], nullptr, &now);
      if (now.sa_handler != SIG_DFL) continue;
      struct sigaction sa {};
      sa.sa_handler = forward_stop_signal;
      sigemptyset(&sa.sa_mask);
      for (int s : stop_signals) sigaddset(&sa.sa_mask, s);
      ::sigaction(stop_signals[i], &sa, &previous_action[i]);
    }
  });
}

void add_live_child(pid_t target) {
  for (auto& slot : live_children) {
    pid_t free = 0;
    if (slot.compare_exchange_strong(free, target)) return;
  }
}

void remove_live_child(pid_t target) {
  for (auto& slot : live_children) {
    pid_t was = target;
    if (slot.compare_exchange_strong(was, 0)) return;
  }
}

sigset_t block_stop_signals() {
  sigset_t block, old;
  sigemptyset(&block);
  for (int s : stop_signals) sigaddset(&block, s);
  ::pthread_sigmask(SIG_BLOCK, &block, &old);
  return old;
}

}  // namespace

std::string ChildResult::describe() const {
  if (signal) return "killed by signal " + std::to_string(signal) + " (" + strsignal(signal) + ")";
  if (exit_code == 127) return "exit 127 (could not start)";
  return "exit " + std::to_string(exit_code);
}

fs::path self_executable(bool* replaced) {
  std::string p = fs::read_symlink("/proc/self/exe").string();
  const std::string deleted = " (deleted)";
  const bool gone = p.size() > deleted.size() && p.ends_with(deleted);
  if (gone) p.resize(p.size() - deleted.size());
  if (replaced) *replaced = gone;
  return p;
}

ChildSpec self_child_spec(const std::vector<std::string>& args) {
  ChildSpec s;
  s.argv.push_back(self_executable().string());
  s.argv.insert(s.argv.end(), args.begin(), args.end());
  s.exec_path = "/proc/self/exe";  // this build, even if the file was relinked meanwhile
  return s;
}

ChildProcess::ChildProcess(ChildSpec spec) : spec_(std::move(spec)), start_(std::chrono::steady_clock::now()) {
  auto fail_now = [&](const std::string& why) {
    emit(why);
    result_ = ChildResult{127, 0, 0};
  };
  if (!spec_.log.empty()) {
    std::error_code ec;
    if (spec_.log.has_parent_path()) fs::create_directories(spec_.log.parent_path(), ec);
    log_fd_ = ::open(spec_.log.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | (spec_.truncate_log ? O_TRUNC : O_APPEND), 0644);
  }
  int fds[2] = {-1, -1};
  if (spec_.on_line && pipe2(fds, O_CLOEXEC) != 0) {
    fail_now(std::string("cannot create a pipe: ") + std::strerror(errno));
    return;
  }
  // Everything the child needs is prepared before fork: after it, only async-signal-safe calls.
  std::vector<char*> args;
  for (auto& a : spec_.argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const int out_fd = spec_.on_line ? fds[1] : log_fd_;
  const std::string cannot = "cannot start " + (spec_.argv.empty() ? std::string("(nothing)") : spec_.argv[0]) + ": ";
  if (args.size() < 2) {
    fail_now(cannot + "no command");
    return;
  }
  // Stop signals wait until the child is in the list (and, in the child, until the
  // default actions are back), so none slips between fork and exec.
  forward_stop_signals_to_children();
  const sigset_t unblocked = block_stop_signals();
  pid_ = ::fork();
  if (pid_ != 0) {
    if (pid_ > 0) {
      if (spec_.own_process_group) ::setpgid(pid_, pid_);  // both sides: no race with terminate()
      add_live_child(spec_.own_process_group ? -pid_ : pid_);
    }
    ::pthread_sigmask(SIG_SETMASK, &unblocked, nullptr);
  }
  if (pid_ < 0) {
    if (fds[0] >= 0) ::close(fds[0]), ::close(fds[1]);
    fail_now(std::string("cannot fork: ") + std::strerror(errno));
    return;
  }
  if (pid_ == 0) {
    for (int sig : stop_signals) ::signal(sig, SIG_DFL);
    ::pthread_sigmask(SIG_SETMASK, &unblocked, nullptr);
    if (spec_.own_process_group) ::setpgid(0, 0);
    const int null = ::open("/dev/null", O_RDWR);
    if (null >= 0) ::dup2(null, STDIN_FILENO);
    const int to = out_fd >= 0 ? out_fd : null;
    if (to >= 0) {
      ::dup2(to, STDOUT_FILENO);
      ::dup2(to, STDERR_FILENO);
    }
    if (!spec_.cwd.empty() && ::chdir(spec_.cwd.c_str()) != 0) {
      const std::string msg = cannot + "cannot enter " + spec_.cwd.string() + "\n";
      [[maybe_unused]] auto n = ::write(STDERR_FILENO, msg.data(), msg.size());
      ::_exit(127);
    }
    for (const auto& [k, v] : spec_.env) ::setenv(k.c_str(), v.c_str(), 1);
    if (!spec_.exec_path.empty()) ::execv(spec_.exec_path.c_str(), args.data());
    else ::execvp(args[0], args.data());
    const std::string msg = cannot + std::strerror(errno) + "\n";
    [[maybe_unused]] auto n = ::write(STDERR_FILENO, msg.data(), msg.size());
    ::_exit(127);
  }
  if (spec_.on_line) {
    ::close(fds[1]);
    pipe_ = fds[0];
  }
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !result_) {
    terminate(SIGKILL);
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    remove_live_child(spec_.own_process_group ? -pid_ : pid_);
  }
  if (pipe_ >= 0) ::close(pipe_);
  if (log_fd_ >= 0) ::close(log_fd_);
}

void ChildProcess::emit(const std::string& line) {
  if (log_fd_ >= 0) {
    const std::string l = line + "\n";
    [[maybe_unused]] auto n = ::write(log_fd_, l.data(), l.size());
  }
  if (spec_.on_line) spec_.on_line(line);
}

bool ChildProcess::drain(std::chrono::milliseconds timeout) {
  if (pipe_ < 0) return false;
  pollfd p{pipe_, POLLIN, 0};
  const int ready = ::poll(&p, 1, static_cast<int>(timeout.count()));
  if (ready <= 0) return true;  // nothing yet (or EINTR)
  char buf[4096];
  const ssize_t n = ::read(pipe_, buf, sizeof buf);
  if (n < 0 && errno == EINTR) return true;
  if (n <= 0) {
    if (!pending_.empty()) emit(pending_);
    pending_.clear();
    ::close(pipe_);
    pipe_ = -1;
    return false;
  }
  for (ssize_t i = 0; i < n; ++i) {
    if (buf[i] == '\n' || buf[i] == '\r') {
      if (!pending_.empty()) emit(pending_);
      pending_.clear();
    } else {
      pending_.push_back(buf[i]);
    }
  }
  return true;
}

std::optional<ChildResult> ChildProcess::poll(std::chrono::milliseconds timeout) {
  if (result_) return result_;
  if (pipe_ >= 0) {
    drain(timeout);
    if (pipe_ >= 0) return std::nullopt;  // output still open: the child (or its children) runs
  }
  int status = 0;
  pid_t r;
  while ((r = ::waitpid(pid_, &status, pipe_ < 0 && !spec_.on_line ? WNOHANG : 0)) < 0 && errno == EINTR) {
  }
  if (r == 0) {
    if (timeout.count() > 0) {
      // No pipe to wait on: sleep in small slices so an end is seen quickly.
      const auto until = std::chrono::steady_clock::now() + timeout;
      while (std::chrono::steady_clock::now() < until) {
        ::usleep(10000);
        if ((r = ::waitpid(pid_, &status, WNOHANG)) != 0) break;
      }
    }
    if (r == 0) return std::nullopt;
  }
  ChildResult res;
  if (r < 0) {
    res.exit_code = 127;
  } else if (WIFEXITED(status)) {
    res.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    res.signal = WTERMSIG(status);
    res.exit_code = 128 + res.signal;
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  remove_live_child(spec_.own_process_group ? -pid_ : pid_);
  result_ = res;
  return result_;
}

ChildResult ChildProcess::wait() {
  for (;;)
    if (auto r = poll(std::chrono::milliseconds(1000))) return *r;
}

void ChildProcess::terminate(int signal) {
  if (pid_ <= 0 || result_) return;
  if (spec_.own_process_group) ::kill(-pid_, signal);
  else ::kill(pid_, signal);
}

std::vector<std::pair<std::size_t, ChildResult>> poll_children(const std::vector<ChildProcess*>& children,
                                                              std::chrono::milliseconds timeout) {
  std::vector<pollfd> fds;
  for (ChildProcess* c : children)
    if (c->output_fd() >= 0) fds.push_back({c->output_fd(), POLLIN, 0});
  if (!fds.empty()) ::poll(fds.data(), fds.size(), static_cast<int>(timeout.count()));
  std::vector<std::pair<std::size_t, ChildResult>> ended;
  for (std::size_t i = 0; i < children.size(); ++i) {
    // Output that is there is read without waiting; a child without a pipe is only checked.
    const auto wait = fds.empty() ? timeout / static_cast<long>(children.size()) : std::chrono::milliseconds(0);
    if (auto r = children[i]->poll(wait)) ended.emplace_back(i, *r);
  }
  return ended;
}

ChildResult run_child(const std::vector<std::string>& argv, const fs::path& log,
                      const std::function<void(const std::string&)>& on_line) {
  ChildSpec s;
  s.argv = argv;
  s.log = log;
  s.on_line = on_line ? on_line : [](const std::string&) {};
  return ChildProcess(std::move(s)).wait();
}

}  // namespace mpapic

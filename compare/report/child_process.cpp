#include "compare/report/child_process.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <fstream>

namespace mpapic {

std::string ChildResult::describe() const {
  if (signal) return "killed by signal " + std::to_string(signal) + " (" + strsignal(signal) + ")";
  if (exit_code == 127) return "exit 127 (could not start)";
  return "exit " + std::to_string(exit_code);
}

std::filesystem::path self_executable() { return std::filesystem::read_symlink("/proc/self/exe"); }

ChildResult run_child(const std::vector<std::string>& argv, const std::filesystem::path& log,
                      const std::function<void(const std::string&)>& on_line) {
  ChildResult result;
  const auto start = std::chrono::steady_clock::now();
  std::ofstream log_out;
  if (!log.empty()) {
    std::filesystem::create_directories(log.parent_path());
    log_out.open(log, std::ios::app);
  }
  auto emit = [&](const std::string& line) {
    if (log_out) log_out << line << "\n" << std::flush;
    if (on_line) on_line(line);
  };

  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    emit(std::string("cannot create a pipe: ") + std::strerror(errno));
    result.exit_code = 127;
    return result;
  }
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);

  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    emit(std::string("cannot fork: ") + std::strerror(errno));
    result.exit_code = 127;
    return result;
  }
  if (pid == 0) {
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    execvp(args[0], args.data());
    const std::string msg = std::string("cannot start ") + argv[0] + ": " + std::strerror(errno) + "\n";
    [[maybe_unused]] auto n = write(STDERR_FILENO, msg.data(), msg.size());
    _exit(127);
  }
  close(fds[1]);
  std::string pending;
  char buf[4096];
  for (;;) {
    const ssize_t n = read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    for (ssize_t i = 0; i < n; ++i) {
      if (buf[i] == '\n' || buf[i] == '\r') {
        if (!pending.empty()) emit(pending);
        pending.clear();
      } else {
        pending.push_back(buf[i]);
      }
    }
  }
  if (!pending.empty()) emit(pending);
  close(fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status)) {
    result.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    result.signal = WTERMSIG(status);
    result.exit_code = 128 + result.signal;
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace mpapic

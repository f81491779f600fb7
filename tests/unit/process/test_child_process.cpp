// A stop signal to mpapic must reach the children it started. An OpenFOAM child runs in
// its own process group (so terminate() reaches mpirun's ranks), out of reach of a kill of
// mpapic and of Ctrl-C: `kill` of a `mpapic foam` left its pimpleFoam running.
#include <gtest/gtest.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <string>
#include <thread>

#include "process/child_process.hpp"

namespace mpapic {
namespace {

// Waits up to `seconds` for `pid` (our child, or adopted as subreaper) to end.
bool ends_within(pid_t pid, double seconds, int* status) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (::waitpid(pid, status, WNOHANG) == pid) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

void stop_signal_reaches_child(int sig, bool own_group) {
  // This test process adopts orphans, so the grandchild can be waited for after the
  // middle process (playing mpapic) has gone.
  ASSERT_EQ(::prctl(PR_SET_CHILD_SUBREAPER, 1), 0);
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t middle = ::fork();
  ASSERT_GE(middle, 0);
  if (middle == 0) {
    ::close(fds[0]);
    // mpapic as a terminal starts it: default actions. (A CI shell may start this test with
    // SIGINT ignored; mpapic rightly keeps an ignored signal ignored.)
    for (int s : {SIGTERM, SIGINT, SIGHUP}) std::signal(s, SIG_DFL);
    ChildSpec spec;
    spec.argv = {"sleep", "60"};
    spec.own_process_group = own_group;
    ChildProcess sleeper(std::move(spec));
    const pid_t pid = sleeper.pid();
    [[maybe_unused]] auto n = ::write(fds[1], &pid, sizeof pid);
    sleeper.wait();
    ::_exit(0);
  }
  ::close(fds[1]);
  pid_t grandchild = 0;
  ASSERT_EQ(::read(fds[0], &grandchild, sizeof grandchild), static_cast<ssize_t>(sizeof grandchild));
  ::close(fds[0]);
  ASSERT_EQ(::kill(middle, sig), 0);
  int status = 0;
  ASSERT_TRUE(ends_within(middle, 10, &status));
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << "mpapic should end by the signal it got";
  const bool ended = ends_within(grandchild, 10, &status);
  if (!ended) ::kill(grandchild, SIGKILL), ::waitpid(grandchild, &status, 0);
  EXPECT_TRUE(ended) << "the child kept running after mpapic got signal " << sig;
  if (ended) {
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig);
  }
}

TEST(ChildProcess, StopSignalsReachAChildInItsOwnProcessGroup) {
  stop_signal_reaches_child(SIGTERM, true);
  stop_signal_reaches_child(SIGINT, true);
}

TEST(ChildProcess, StopSignalsReachAChildInOurProcessGroup) { stop_signal_reaches_child(SIGTERM, false); }

}  // namespace
}  // namespace mpapic

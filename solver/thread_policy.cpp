#include "solver/thread_policy.hpp"

#include <unistd.h>

#include <cstdlib>

namespace mpapic {

void prefer_passive_wait(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY")) return;
  if (setenv("OMP_WAIT_POLICY", "passive", 1) != 0) return;
  execv("/proc/self/exe", argv);
  // Only reached if exec failed: carry on with libgomp's default (spin, then sleep).
}

}  // namespace mpapic

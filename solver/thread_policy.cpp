#include "solver/thread_policy.hpp"

#include <unistd.h>

#include <cstdlib>

namespace mpapic {

void prefer_passive_wait(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") || std::getenv("GOMP_SPINCOUNT")) return;
  // Sleep after ~10 us of spinning (libgomp's default spins ~300k times, a few hundred us,
  // before it sleeps): back-to-back parallel regions of one solve still find the threads
  // awake, a descheduled partner no longer costs a spinning core.
  if (setenv("GOMP_SPINCOUNT", "10000", 1) != 0) return;
  execv("/proc/self/exe", argv);
  // Only reached if exec failed: carry on with libgomp's default (spin, then sleep).
}

}  // namespace mpapic

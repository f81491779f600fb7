#pragma once
// OpenMP threads that sleep while they wait instead of spinning. On a shared machine a
// spinning thread holds its core while the thread it waits for is descheduled: two threads
// ran slower than one whenever the other core was busy. libgomp reads its environment once,
// when it is loaded, so the variable is set here and the program executed again.

namespace mpapic {

// Call first in main. Unless the user set OMP_WAIT_POLICY or GOMP_SPINCOUNT (then they are
// kept), sets GOMP_SPINCOUNT=10000 (spin ~10 us, then sleep; OMP_WAIT_POLICY=passive
// sleeps at once, which costs a wake-up per parallel region) and re-executes
// /proc/self/exe with the same arguments; returns only when the user chose, or the
// re-execution failed (then libgomp's default stays).
void prefer_passive_wait(char** argv);

}  // namespace mpapic

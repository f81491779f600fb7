#pragma once
// OpenMP threads that sleep while they wait instead of spinning. On a shared machine a
// spinning thread holds its core while the thread it waits for is descheduled: two threads
// ran slower than one whenever the other core was busy. libgomp reads OMP_WAIT_POLICY once,
// when it is loaded, so the variable is set here and the program executed again.

namespace mpapic {

// Call first in main. Unless the user set OMP_WAIT_POLICY (then it is kept), sets it to
// "passive" and re-executes /proc/self/exe with the same arguments; returns only when the
// policy was already set or the re-execution failed (then the default policy stays).
void prefer_passive_wait(char** argv);

}  // namespace mpapic

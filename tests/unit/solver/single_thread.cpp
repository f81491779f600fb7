// CTest runs two test processes at once on the CI's two cores: one OpenMP thread each
// keeps them from stalling each other at every parallel region.
#include <omp.h>

namespace {
const int single_thread = (omp_set_num_threads(1), 0);
}  // namespace

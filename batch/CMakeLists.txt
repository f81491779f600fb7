# Batches of runs. Two targets, so that dependencies point downward:
# - mpapic_process: the one child-process implementation (fork/exec, logs, process
#   groups); below everything that starts programs (openfoam_cases, report, batch).
# - mpapic_batch: the plan of a paired batch and its executors (local, slurm), above
#   openfoam_cases and compare/report, below apps.
add_library(mpapic_process child_process.cpp)
target_include_directories(mpapic_process PUBLIC ${PROJECT_SOURCE_DIR})

add_library(mpapic_batch
  plan.cpp
  local_executor.cpp
  slurm_executor.cpp
)
target_link_libraries(mpapic_batch PUBLIC mpapic_process mpapic_report mpapic_openfoam_cases mpapic_data_formats)

# Batches of runs: the plan of a paired batch (which runs, their names, the OpenFOAM
# reference's reuse key) and its executors (local, slurm); above openfoam_cases and
# compare/report, below apps. Child processes come from process/.
add_library(mpapic_batch
  pair_plan.cpp
  plan.cpp
  local_executor.cpp
  slurm_executor.cpp
)
target_link_libraries(mpapic_batch PUBLIC mpapic_process mpapic_report mpapic_openfoam_cases mpapic_data_formats)

# Child processes: the one fork/exec implementation (logs, process groups, stop signals),
# below everything that starts programs (openfoam_cases, batch, apps).
add_library(mpapic_process child_process.cpp)
target_include_directories(mpapic_process PUBLIC ${PROJECT_SOURCE_DIR})

# OpenFOAM case generation and running: meshes, dictionaries, fields, the run with
# progress and the postProcessing -> csv conversion. Talks to OpenFOAM only through
# files and its command-line utilities (no OpenFOAM headers).
add_library(mpapic_openfoam_cases
  foam_mesh.cpp
  foam_case.cpp
  foam_run.cpp
)
target_include_directories(mpapic_openfoam_cases PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mpapic_openfoam_cases PUBLIC mpapic_data_formats mpapic_process)

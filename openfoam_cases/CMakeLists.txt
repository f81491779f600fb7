# OpenFOAM case generation and running. Filled in by the [foam] work.
add_library(mpapic_openfoam_cases INTERFACE)
target_link_libraries(mpapic_openfoam_cases INTERFACE mpapic_data_formats)

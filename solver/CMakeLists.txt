# The micropolar APIC library. Never includes VTK or OpenFOAM headers.
add_library(mpapic_solver INTERFACE)
target_include_directories(mpapic_solver INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(mpapic_solver INTERFACE mpapic_data_formats Eigen3::Eigen OpenMP::OpenMP_CXX)

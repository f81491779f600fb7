# The micropolar APIC library. Never includes VTK or OpenFOAM headers.
file(GLOB MPAPIC_SOLVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mpapic_solver ${MPAPIC_SOLVER_SOURCES})
target_include_directories(mpapic_solver PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mpapic_solver PUBLIC mpapic_data_formats Eigen3::Eigen OpenMP::OpenMP_CXX)

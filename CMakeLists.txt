cmake_minimum_required(VERSION 3.22)
project(mpapic VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MPAPIC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MPAPIC_BUILD_BENCH "Build the Google Benchmark programs" ON)
# Only data_formats and the libFuzzer targets of tests/fuzz (clang; the `fuzz` preset).
option(MPAPIC_FUZZ "Build only the fuzz targets (clang, libFuzzer)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
if(NOT MPAPIC_FUZZ)
  find_package(OpenMP REQUIRED)
endif()
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(VTK REQUIRED COMPONENTS
  CommonCore CommonDataModel IOXML IOLegacy IOGeometry IOParallel ParallelCore FiltersCore FiltersGeneral
  ImagingCore IOImage RenderingCore RenderingFreeType InteractionStyle)

# Version, build flags and git revision for provenance in run.json / metrics.json. The
# revision is read at every build (cmake/git_revision.cmake), not once at configure time,
# so an incremental build does not carry the commit it was configured at.
set(MPAPIC_GIT_REVISION_SOURCE ${CMAKE_BINARY_DIR}/generated/git_revision.cpp)
set(MPAPIC_GIT_REVISION_SCRIPT ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
  -DOUT=${MPAPIC_GIT_REVISION_SOURCE} -P ${CMAKE_SOURCE_DIR}/cmake/git_revision.cmake)
execute_process(COMMAND ${MPAPIC_GIT_REVISION_SCRIPT})
add_custom_target(mpapic_git_revision COMMAND ${MPAPIC_GIT_REVISION_SCRIPT}
  BYPRODUCTS ${MPAPIC_GIT_REVISION_SOURCE} VERBATIM)
string(TOUPPER "${CMAKE_BUILD_TYPE}" MPAPIC_BUILD_TYPE_UPPER)
string(REGEX REPLACE " +" " " MPAPIC_BUILD_FLAGS "${CMAKE_BUILD_TYPE}: ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${MPAPIC_BUILD_TYPE_UPPER}}")
string(STRIP "${MPAPIC_BUILD_FLAGS}" MPAPIC_BUILD_FLAGS)
configure_file(data_formats/version.hpp.in ${CMAKE_BINARY_DIR}/generated/mpapic_version.hpp @ONLY)

if(MPAPIC_FUZZ)
  add_subdirectory(data_formats)
  add_subdirectory(tests/fuzz)
  return()
endif()

# Libraries depend downward only: apps -> batch -> compare, solver, openfoam_cases ->
# process, data_formats (process: child processes, below everything that starts one).
add_subdirectory(data_formats)
add_subdirectory(process)
add_subdirectory(solver)
add_subdirectory(openfoam_cases)
add_subdirectory(compare)
add_subdirectory(compare/report)
add_subdirectory(batch)
add_subdirectory(apps)

if(MPAPIC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MPAPIC_BUILD_BENCH)
  add_subdirectory(bench)
endif()

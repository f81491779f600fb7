find_package(GTest REQUIRED)
include(GoogleTest)

# One GoogleTest executable per library folder: tests/unit/<area>/*.cpp -> test_<area>.
function(mpapic_unit_tests area)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/${area}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${area} ${sources})
  target_link_libraries(test_${area} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_${area} PRIVATE
    MPAPIC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" MPAPIC_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(test_${area} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()

mpapic_unit_tests(data_formats mpapic_data_formats ${VTK_LIBRARIES})
mpapic_unit_tests(solver mpapic_solver)
mpapic_unit_tests(openfoam_cases mpapic_openfoam_cases)
mpapic_unit_tests(compare mpapic_compare PkgConfig::FFTW3)
mpapic_unit_tests(process mpapic_process)
mpapic_unit_tests(batch mpapic_batch)
if(TARGET test_compare)
  target_link_libraries(test_compare PRIVATE mpapic_report)  # check, reference files
endif()

# Integration tests (CTest, running the mpapic command) live in tests/integration/.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/integration/CMakeLists.txt)
  add_subdirectory(integration)
endif()

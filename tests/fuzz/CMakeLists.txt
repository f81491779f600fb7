# libFuzzer targets for the readers of user input (clang only: cmake --preset fuzz).
# scripts/fuzz.sh runs each for a bounded time from its seed corpus tests/fuzz/corpus/<name>/.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "tests/fuzz needs clang (libFuzzer): cmake --preset fuzz")
endif()
foreach(name case_file set pvd vti series reference)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE mpapic_data_formats ${VTK_LIBRARIES})
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(fuzz_${name} PRIVATE MPAPIC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()

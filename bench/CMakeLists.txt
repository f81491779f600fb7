find_package(benchmark REQUIRED)
# One Google Benchmark program per bench/bench_*.cpp.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE mpapic_solver mpapic_openfoam_cases mpapic_compare mpapic_data_formats benchmark::benchmark)
endforeach()
# bench_solver_step reads the shipped cases.
if(TARGET bench_solver_step)
  target_compile_definitions(bench_solver_step PRIVATE MPAPIC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# Integration tests: the mpapic command on shipped cases, checked against references.

# Lid-driven cavity at Re 100, 128^2, against Ghia, Ghia & Shin 1982 (label: slow).
add_executable(check_cavity_centreline check_cavity_centreline.cpp)
target_link_libraries(check_cavity_centreline PRIVATE mpapic_data_formats)
add_test(NAME cavity_2d_ghia
  COMMAND ${CMAKE_COMMAND} -E env OMP_NUM_THREADS=1
          sh -c "$<TARGET_FILE:mpapic> run ${PROJECT_SOURCE_DIR}/cases/cavity_2d.toml --out ${CMAKE_CURRENT_BINARY_DIR}/cavity_2d --set time.end=10 --quiet && $<TARGET_FILE:check_cavity_centreline> ${CMAKE_CURRENT_BINARY_DIR}/cavity_2d ${PROJECT_SOURCE_DIR}/tests/reference/ghia1982_re100_u.csv 0.02")
set_tests_properties(cavity_2d_ghia PROPERTIES LABELS "integration;slow" TIMEOUT 1200)

# [pair] check, report, pair (tests/integration/*_cli.sh, tests/integration/pair_ci/).
add_test(NAME check_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_cli.sh $<TARGET_FILE:mpapic>)
add_test(NAME report_browser COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report_browser.sh $<TARGET_FILE:mpapic> ${PROJECT_SOURCE_DIR})
add_test(NAME pair_batch COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pair_batch.sh $<TARGET_FILE:mpapic> ${PROJECT_SOURCE_DIR})
# Small real cases against stored references (tests/reference/NAME.json, written by
# MPAPIC_UPDATE_REFERENCES=1 ctest -R pair_ci). Each uses both cores: one at a time.
foreach(name vortex_sheet_2d_ci channel_2d_ci)
  if(EXISTS ${PROJECT_SOURCE_DIR}/tests/reference/${name}.json)
    add_test(NAME pair_ci_${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pair_ci.sh $<TARGET_FILE:mpapic>
             ${PROJECT_SOURCE_DIR} ${name} ${PROJECT_BINARY_DIR}/tests/pair_ci)
    set_tests_properties(pair_ci_${name} PROPERTIES TIMEOUT 900 PROCESSORS 2 RESOURCE_LOCK mpapic_cores)
  endif()
endforeach()
# Bad case input: a message naming the key and exit status 2.
add_test(NAME run_bad_input_exits_2
  COMMAND sh -c "$<TARGET_FILE:mpapic> run ${PROJECT_SOURCE_DIR}/cases/taylor_green_2d.toml --out ${CMAKE_CURRENT_BINARY_DIR}/bad --set micropolar.nu_t=-1 --quiet 2> ${CMAKE_CURRENT_BINARY_DIR}/bad.err; test $? -eq 2 && grep -q micropolar.nu_t ${CMAKE_CURRENT_BINARY_DIR}/bad.err")
set_tests_properties(run_bad_input_exits_2 PROPERTIES LABELS integration)

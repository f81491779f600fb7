# Integration tests: the mpapic command run end to end (CTest).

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

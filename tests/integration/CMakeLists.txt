# Integration tests: the mpapic command run end to end (CTest).

# [pair] check, report, pair (tests/integration/*_cli.sh, tests/integration/pair_ci/).
add_test(NAME check_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_cli.sh $<TARGET_FILE:mpapic>)
add_test(NAME report_browser COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report_browser.sh $<TARGET_FILE:mpapic> ${PROJECT_SOURCE_DIR})
add_test(NAME pair_batch COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pair_batch.sh $<TARGET_FILE:mpapic> ${PROJECT_SOURCE_DIR})

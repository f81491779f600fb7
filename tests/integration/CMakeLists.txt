# Integration tests: the mpapic command run end to end (CTest).

# [compare] mpapic compare on real OpenFOAM output (matched vs body-fitted mesh) and its
# exit status 2 on bad input.
add_test(NAME compare_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/compare_cli.sh $<TARGET_FILE:mpapic>
         ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/test_scratch/integration_compare)
set_tests_properties(compare_cli PROPERTIES TIMEOUT 300 ENVIRONMENT "WM_PROJECT_DIR=/usr/share/openfoam")

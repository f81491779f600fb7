# mpapic check: gates a metrics.json on stored references (tolerances, intervals, seed
# ensembles, accepted moves). Beside compare, not under it: it reads compare's output
# files through data_formats only.
add_library(mpapic_check check.cpp)
target_include_directories(mpapic_check PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mpapic_check PUBLIC mpapic_data_formats)

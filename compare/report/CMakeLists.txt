# Checks against stored references, reports and paired runs: the user-facing end of the
# comparison. Its own target (mpapic_report) so it builds before and apart from mpapic_compare.
add_library(mpapic_report
  check.cpp
)
target_link_libraries(mpapic_report PUBLIC mpapic_data_formats)

# The report page and its plots come from report.py (matplotlib). mpapic finds it next to
# an installed executable (../share/mpapic/report.py) or, in the build tree, at this path.
target_compile_definitions(mpapic_report PUBLIC
  MPAPIC_REPORT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/report.py")
install(FILES report.py render_q.py DESTINATION share/mpapic)

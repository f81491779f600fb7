# The report page and its plots come from report.py (matplotlib), render_q.py the 3D Q
# isosurfaces. mpapic finds report.py next to an installed executable
# (../share/mpapic/report.py) or, in the build tree, at the path this target gives.
add_library(mpapic_report INTERFACE)
target_compile_definitions(mpapic_report INTERFACE
  MPAPIC_REPORT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/report.py")
install(FILES report.py render_q.py DESTINATION share/mpapic)

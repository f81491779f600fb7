# The mpapic command line: one file per subcommand (*_command.cpp), main.cpp registers them.
file(GLOB MPAPIC_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_command.cpp)
add_executable(mpapic main.cpp ${MPAPIC_COMMAND_SOURCES})
target_link_libraries(mpapic PRIVATE mpapic_solver mpapic_openfoam_cases mpapic_compare mpapic_data_formats CLI11::CLI11)
target_link_libraries(mpapic PRIVATE mpapic_report mpapic_check mpapic_batch)

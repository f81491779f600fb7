# Case files, field files and metrics: every format that crosses a library boundary.
add_library(mpapic_data_formats
  case_file.cpp
  case_geometry.cpp
  grid_frame_vtk.cpp
  foam_vtk.cpp
  foam_native.cpp
  time_series_csv.cpp
  force_coefficients.cpp
  metrics.cpp
  json_file.cpp
  file_write.cpp
  foam_dictionary.cpp
  reference.cpp
)
target_include_directories(mpapic_data_formats PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_sources(mpapic_data_formats PRIVATE ${MPAPIC_GIT_REVISION_SOURCE})
add_dependencies(mpapic_data_formats mpapic_git_revision)
target_link_libraries(mpapic_data_formats
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::TOMLPP ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS mpapic_data_formats MODULES ${VTK_LIBRARIES})

# HDF5 checkpoints and field frames with XDMF sidecars (checkpoint.cpp, checkpoint.md).
target_sources(mpapic_data_formats PRIVATE checkpoint.cpp)
target_link_libraries(mpapic_data_formats PRIVATE HDF5::HDF5)

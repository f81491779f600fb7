# Resampling, spectra (FFTW), vorticity statistics, metrics, images: mpapic compare.
add_library(mpapic_compare
  sampled_field.cpp
  resample.cpp
  spectra.cpp
  vorticity.cpp
  field_images.cpp
  regions.cpp
  time_average.cpp
  frame_measures.cpp
  energy_budget.cpp
  restriction.cpp
  run_inputs.cpp
  convergence.cpp
  compare_runs.cpp
  benchmarks.cpp
  force_statistics.cpp
  paraview_script.cpp
)
target_link_libraries(mpapic_compare
  PUBLIC mpapic_data_formats ${VTK_LIBRARIES}
  PRIVATE PkgConfig::FFTW3 Eigen3::Eigen)
vtk_module_autoinit(TARGETS mpapic_compare MODULES ${VTK_LIBRARIES})

# The 512^3 DNS curve of the Taylor-Green vortex at Re 1600 (benchmarks.cpp, "dissipation"),
# compiled in from its one copy, tests/reference/tgv_re1600_dns.csv: compare needs no data path.
set(MPAPIC_TGV_DNS ${PROJECT_SOURCE_DIR}/tests/reference/tgv_re1600_dns.csv)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${MPAPIC_TGV_DNS})
file(READ ${MPAPIC_TGV_DNS} MPAPIC_TGV_DNS_TEXT)
configure_file(tgv_re1600_dns.inc.in ${CMAKE_BINARY_DIR}/generated/tgv_re1600_dns.inc @ONLY)

# The ParaView side-by-side script compare writes beside its outputs (paraview_script.cpp),
# compiled in from its one copy, compare/paraview_side_by_side.py.
set(MPAPIC_PARAVIEW_PY ${CMAKE_CURRENT_SOURCE_DIR}/paraview_side_by_side.py)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${MPAPIC_PARAVIEW_PY})
file(READ ${MPAPIC_PARAVIEW_PY} MPAPIC_PARAVIEW_SCRIPT)
configure_file(paraview_side_by_side.inc.in ${CMAKE_BINARY_DIR}/generated/paraview_side_by_side.inc @ONLY)

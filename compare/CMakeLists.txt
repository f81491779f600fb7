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
  run_inputs.cpp
  convergence.cpp
  compare_runs.cpp
  benchmarks.cpp
)
target_link_libraries(mpapic_compare
  PUBLIC mpapic_data_formats ${VTK_LIBRARIES}
  PRIVATE PkgConfig::FFTW3 Eigen3::Eigen)
vtk_module_autoinit(TARGETS mpapic_compare MODULES ${VTK_LIBRARIES})

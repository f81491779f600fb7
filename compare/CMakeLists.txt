# Resampling, spectra, vorticity statistics, metrics. Filled in by the [compare] work.
add_library(mpapic_compare INTERFACE)
target_link_libraries(mpapic_compare INTERFACE mpapic_data_formats)

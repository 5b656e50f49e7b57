add_library(kiln_reconstruct STATIC
  adaptive_plan.cpp
  error_estimate.cpp
  filter.cpp
  filter_atrous.cpp
  filter_auto.cpp
  filter_bilateral.cpp
  filter_box.cpp
  filter_io.cpp
  filter_nfor.cpp
  filter_nlmeans.cpp
  metric_flip.cpp
  metrics.cpp
  plane_ops.cpp
  sample_allocation.cpp
)
target_include_directories(kiln_reconstruct PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(kiln_reconstruct PUBLIC kiln_render TBB::tbb PRIVATE opencv_core opencv_imgproc)
# Floating-point compares (max, clamps) in the row loops of these filters may
# then be if-converted and vectorised; nothing here relies on FP exceptions.
set_source_files_properties(filter_atrous.cpp filter_bilateral.cpp PROPERTIES COMPILE_OPTIONS
                            -fno-trapping-math)

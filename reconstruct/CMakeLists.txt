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
# The filters' row loops in 256-bit registers where the building machine has
# AVX2 (not FMA: without contraction every sum and product is the one SSE2
# computes, so the output is bitwise the same; nfor measured 6-10% faster).
# The binary then needs AVX2; `kiln` checks for it at start.
# -DKILN_AVX2=OFF builds for any x86-64.
include(CheckCXXSourceRuns)
check_cxx_source_runs("int main() { return __builtin_cpu_supports(\"avx2\") ? 0 : 1; }"
                      KILN_HOST_HAS_AVX2)
option(KILN_AVX2 "Compile the reconstruction filters for AVX2 (no FMA)" ${KILN_HOST_HAS_AVX2})
if(KILN_AVX2)
  target_compile_options(kiln_reconstruct PRIVATE -mavx2)
  target_compile_definitions(kiln_reconstruct PUBLIC KILN_RECONSTRUCT_AVX2=1)
endif()

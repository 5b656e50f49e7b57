# Reconstruction: the filters, the adaptive sampler's error estimates and
# allocation, and the image metrics; one object library per part, joined
# into kiln_reconstruct.
add_library(kiln_reconstruct_deps INTERFACE)
target_link_libraries(kiln_reconstruct_deps INTERFACE kiln_render TBB::tbb opencv_core
                                                      opencv_imgproc)

# The filters' row loops in 256-bit registers where the building machine has
# AVX2 (not FMA: without contraction every sum and product is the one SSE2
# computes, so the output is bitwise the same). The binary then needs AVX2;
# `kiln` checks for it at start. -DKILN_AVX2=OFF builds for any x86-64.
include(CheckCXXSourceRuns)
check_cxx_source_runs("int main() { return __builtin_cpu_supports(\"avx2\") ? 0 : 1; }"
                      KILN_HOST_HAS_AVX2)
option(KILN_AVX2 "Compile the reconstruction filters for AVX2 (no FMA)" ${KILN_HOST_HAS_AVX2})

set(KILN_RECONSTRUCT_PARTS filters adaptive metrics)
add_library(kiln_reconstruct STATIC)
foreach(part ${KILN_RECONSTRUCT_PARTS})
  add_subdirectory(${part})
  target_link_libraries(kiln_reconstruct_${part} PUBLIC kiln_reconstruct_deps)
  if(KILN_AVX2)
    target_compile_options(kiln_reconstruct_${part} PRIVATE -mavx2)
  endif()
  target_sources(kiln_reconstruct PRIVATE $<TARGET_OBJECTS:kiln_reconstruct_${part}>)
endforeach()
target_link_libraries(kiln_reconstruct PUBLIC kiln_render TBB::tbb
                                       PRIVATE opencv_core opencv_imgproc)
if(KILN_AVX2)
  target_compile_definitions(kiln_reconstruct PUBLIC KILN_RECONSTRUCT_AVX2=1)
endif()

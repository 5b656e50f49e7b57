# The benchmarks behind `kiln bench`: each prints its figures and is run by
# hand, never asserted.
add_library(kiln_bench STATIC
  bench_adaptive.cpp
  bench_cache.cpp
  child_process.cpp
  bench_consistency.cpp
  bench_filters.cpp
  bench_integrators.cpp
  bench_matrix.cpp
  bench_mitsuba.cpp
  bench_rays.cpp
  bench_speed.cpp
  bench_reference.cpp
  bench_samplers.cpp
)
target_link_libraries(kiln_bench PUBLIC kiln_pipeline kiln_report)
# The peers' scripts run from the source tree, as the bundled scenes are read.
target_compile_definitions(kiln_bench PRIVATE KILN_PEERS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/peers"
                                              KILN_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")

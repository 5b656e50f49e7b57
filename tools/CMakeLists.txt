configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/version.h @ONLY)

add_executable(kiln
  kiln.cpp
  report_html.cpp
  adaptive_render.cpp
  bench_adaptive.cpp
  bench_cache.cpp
  bench_filters.cpp
  bench_integrators.cpp
  bench_matrix.cpp
  bench_reference.cpp
  bench_rays.cpp
  bench_samplers.cpp
  svg_plot.cpp
  cache_options.cpp
  cmd_adapt.cpp
  cmd_cache.cpp
  cmd_bench.cpp
  cmd_compare.cpp
  cmd_farm.cpp
  cmd_reconstruct.cpp
  cmd_merge.cpp
  cmd_render.cpp
  film_state.cpp
  defines.cpp
  interrupt.cpp
)
target_include_directories(kiln PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(kiln PRIVATE kiln_render kiln_reconstruct kiln_cache CLI11::CLI11
                                   nlohmann_json::nlohmann_json)
target_compile_definitions(kiln PRIVATE KILN_DATA_DIR="${PROJECT_SOURCE_DIR}/data")

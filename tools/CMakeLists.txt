# The `kiln` command-line tool: one file per command, option groups shared.
add_executable(kiln
  kiln.cpp
  bench_record.cpp
  option_groups.cpp
  cmd_adapt.cpp
  cmd_bench.cpp
  cmd_cache.cpp
  cmd_compare.cpp
  cmd_farm.cpp
  cmd_list.cpp
  cmd_merge.cpp
  cmd_reconstruct.cpp
  cmd_render.cpp
  interrupt.cpp
  typo_hint.cpp
)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(kiln PRIVATE kiln_bench kiln_pipeline kiln_report CLI11::CLI11
                                   nlohmann_json::nlohmann_json)
target_compile_definitions(kiln PRIVATE KILN_DATA_DIR="${PROJECT_SOURCE_DIR}/data")

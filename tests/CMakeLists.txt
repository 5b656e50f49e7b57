include(GoogleTest)

add_executable(kiln_tests
  test_adaptive.cpp
  test_bdpt.cpp
  test_bsdf.cpp
  test_checkpoint.cpp
  test_closed_form.cpp
  test_cli.cpp
  test_consistency.cpp
  test_corpus.cpp
  test_cornell.cpp
  test_determinism.cpp
  test_emission.cpp
  test_exr_files.cpp
  test_environment.cpp
  test_film.cpp
  test_filters.cpp
  test_furnace.cpp
  test_hard_cases.cpp
  test_instancing.cpp
  test_irradiance_cache.cpp
  test_lambert.cpp
  test_light_sampling.cpp
  test_metrics.cpp
  test_plugin_tables.cpp
  test_ply.cpp
  test_real_scenes.cpp
  test_report.cpp
  test_sampler.cpp
  test_scene_xml.cpp
  test_shards.cpp
  test_stale_inputs.cpp
  test_textures.cpp
  test_warp.cpp
  stats.cpp
  cli_helpers.cpp
  damaged_files.cpp
  temp_dir.cpp
  render_helpers.cpp
)
target_include_directories(kiln_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# OpenImageIO reads the test files independently of kiln's own readers.
target_link_libraries(kiln_tests PRIVATE kiln_render kiln_reconstruct kiln_cache kiln_report
                      OpenImageIO::OpenImageIO GTest::gtest_main)
target_compile_definitions(kiln_tests PRIVATE
  KILN_BINARY="$<TARGET_FILE:kiln>"
  KILN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  KILN_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
add_dependencies(kiln_tests kiln)
gtest_discover_tests(kiln_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

# The farm on a real single-node Slurm cluster (tools/setup installs Slurm and
# munge); it starts and stops its own daemons.
add_test(NAME Farm.SlurmClusterShardsMergeBitwiseAndFailCleanly
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/farm-test $<TARGET_FILE:kiln>
                 ${CMAKE_CURRENT_BINARY_DIR}/farm-test)
set_tests_properties(Farm.SlurmClusterShardsMergeBitwiseAndFailCleanly PROPERTIES TIMEOUT 900)

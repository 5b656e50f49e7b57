# libFuzzer targets (clang only; built with -DKILN_FUZZ=ON, run by tools/fuzz).
foreach(target fuzz_scene fuzz_obj fuzz_ply fuzz_exr fuzz_state_files)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE kiln_render kiln_reconstruct kiln_cache)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()

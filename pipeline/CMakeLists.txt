# The pipeline's stages as a library the CLI, the benches and the tests
# drive: adaptive rounds, the irradiance cache's set-up, film state beside an
# EXR, scene parameters, and the whole of `kiln render` (render_session).
# The generated header is included as "pipeline/version.h", like the sources.
configure_file(version.h.in ${CMAKE_BINARY_DIR}/generated/pipeline/version.h @ONLY)
add_library(kiln_pipeline STATIC
  adaptive_render.cpp
  cache_options.cpp
  defines.cpp
  film_state.cpp
  render_session.cpp
)
target_include_directories(kiln_pipeline PUBLIC ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(kiln_pipeline PUBLIC kiln_render kiln_reconstruct kiln_cache)

# The pipeline's stages as a library the CLI, the benches and the tests
# drive: adaptive rounds, the irradiance cache's set-up, film state beside an
# EXR, scene parameters.
add_library(kiln_pipeline STATIC
  adaptive_render.cpp
  cache_options.cpp
  defines.cpp
  film_state.cpp
)
target_link_libraries(kiln_pipeline PUBLIC kiln_render kiln_reconstruct kiln_cache)

add_library(kiln_render_core OBJECT
  plugin_table.cpp
  progress.cpp
  spectrum.cpp
  transform.cpp
  warp.cpp
)
# The CIE tables cmake/CieTables.cmake writes.
target_include_directories(kiln_render_core PRIVATE ${CMAKE_BINARY_DIR}/generated)

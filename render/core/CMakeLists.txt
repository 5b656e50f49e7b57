add_library(kiln_render_core OBJECT
  plugin_table.cpp
  progress.cpp
  transform.cpp
  warp.cpp
)

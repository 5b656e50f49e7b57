add_library(kiln_render_core OBJECT
  progress.cpp
  transform.cpp
  warp.cpp
)

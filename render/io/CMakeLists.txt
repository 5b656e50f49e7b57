add_library(kiln_render_io OBJECT
  image_io.cpp
)

add_library(kiln_render_textures OBJECT
  texture.cpp
)

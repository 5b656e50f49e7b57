add_library(kiln_render_textures OBJECT
  registry.cpp
  texture.cpp
)

add_library(kiln_render_textures OBJECT
  bitmap.cpp
  registry.cpp
  texture.cpp
)

add_library(kiln_render_lights OBJECT
  environment.cpp
  registry.cpp
)

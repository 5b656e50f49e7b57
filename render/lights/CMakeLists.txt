add_library(kiln_render_lights OBJECT
  area.cpp
  environment.cpp
  registry.cpp
)

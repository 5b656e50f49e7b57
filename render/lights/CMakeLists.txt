add_library(kiln_render_lights OBJECT
  area.cpp
  directional_light.cpp
  environment.cpp
  point_light.cpp
  registry.cpp
  spot_light.cpp
  projector.cpp
)

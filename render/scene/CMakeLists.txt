add_library(kiln_render_scene OBJECT
  camera.cpp
  scene.cpp
  scene_sources.cpp
  scene_xml.cpp
)
target_link_libraries(kiln_render_scene PRIVATE pugixml::pugixml)

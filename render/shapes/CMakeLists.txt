add_library(kiln_render_shapes OBJECT
  alpha_test.cpp
  ply_reader.cpp
  registry.cpp
  shape.cpp
)
target_link_libraries(kiln_render_shapes PRIVATE tinyobjloader::tinyobjloader)

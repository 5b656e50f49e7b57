# The renderer: one object library per part of it, joined into kiln_render.
# Every include names its file from the repository root ("render/film/film.h").
add_library(kiln_render_deps INTERFACE)
target_include_directories(kiln_render_deps INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(kiln_render_deps INTERFACE embree TBB::tbb OpenEXR::OpenEXR
                                                 OpenEXR::OpenEXRCore PkgConfig::libdeflate
                                                 PNG::PNG ${CMAKE_DL_LIBS})

set(KILN_RENDER_PARTS core scene shapes lights bsdfs textures integrators samplers film io)
add_library(kiln_render STATIC)
foreach(part ${KILN_RENDER_PARTS})
  add_subdirectory(${part})
  target_link_libraries(kiln_render_${part} PUBLIC kiln_render_deps)
  target_sources(kiln_render PRIVATE $<TARGET_OBJECTS:kiln_render_${part}>)
endforeach()
target_link_libraries(kiln_render PUBLIC kiln_render_deps
  PRIVATE tinyobjloader::tinyobjloader pugixml::pugixml)
# Whatever reads a non-EXR image needs the module beside it.
add_dependencies(kiln_render kiln_image_formats)

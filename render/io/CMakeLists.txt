add_library(kiln_render_io OBJECT
  exr_file.cpp
  exr_core_file.cpp
  exr_zip.cpp
  exr_zip_reader.cpp
  exr_zip_writer.cpp
  image_decoder.cpp
  image_io.cpp
  png_file.cpp
)
target_compile_definitions(kiln_render_io PRIVATE
                           KILN_MODULE_DIR="${CMAKE_LIBRARY_OUTPUT_DIRECTORY}")

# Every image format beyond OpenEXR, through OpenImageIO, loaded when first
# needed (image_decoder.cpp) so that no command pays for its libraries at start.
add_library(kiln_image_formats MODULE image_formats_module.cpp)
set_target_properties(kiln_image_formats PROPERTIES PREFIX "")
target_include_directories(kiln_image_formats PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(kiln_image_formats PRIVATE OpenImageIO::OpenImageIO)

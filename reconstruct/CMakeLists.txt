add_library(kiln_reconstruct STATIC
  metrics.cpp
)
target_include_directories(kiln_reconstruct PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(kiln_reconstruct PUBLIC kiln_render)

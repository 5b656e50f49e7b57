add_library(kiln_cache STATIC
  cache_file.cpp
  debug_aovs.cpp
  integrator_ic.cpp
  irradiance_cache.cpp
  priming.cpp
  record_octree.cpp
  record_sampling.cpp
)
target_link_libraries(kiln_cache PUBLIC kiln_render TBB::tbb)

add_library(kiln_render_samplers OBJECT
  lhs.cpp
  registry.cpp
  sampler.cpp
  sobol.cpp
  stratified.cpp
)

add_library(kiln_render_samplers OBJECT
  lhs.cpp
  sampler.cpp
  sobol.cpp
  stratified.cpp
)

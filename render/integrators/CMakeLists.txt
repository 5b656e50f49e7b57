add_library(kiln_render_integrators OBJECT
  bdpt.cpp
  bsdf_sampling.cpp
  emit_reflect.cpp
  integrator.cpp
  mlt.cpp
  naive.cpp
  nee.cpp
  path.cpp
  renderer.cpp
)

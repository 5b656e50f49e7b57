add_library(kiln_render_integrators OBJECT
  bdpt.cpp
  bsdf_sampling.cpp
  direct.cpp
  emit_reflect.cpp
  integrator.cpp
  mlt.cpp
  naive.cpp
  nee.cpp
  pass_integrator.cpp
  path.cpp
  ray_integrator.cpp
  registry.cpp
  render_loop.cpp
  renderer.cpp
)

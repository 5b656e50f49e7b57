add_library(kiln_render_bsdfs OBJECT
  bsdf.cpp
  bump_map.cpp
  conductor.cpp
  conductor_presets.cpp
  dielectric.cpp
  fresnel.cpp
  mask.cpp
  microfacet.cpp
  normal_map.cpp
  perturbed_normal.cpp
  plastic.cpp
  registry.cpp
  rough_dielectric.cpp
  rough_plastic.cpp
  thin_dielectric.cpp
)

add_library(kiln_render_film OBJECT
  checkpoint.cpp
  film.cpp
  rfilter.cpp
  sample_map.cpp
)

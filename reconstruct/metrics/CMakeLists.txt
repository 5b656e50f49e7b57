add_library(kiln_reconstruct_metrics OBJECT
  flip.cpp
  metrics.cpp
  regions.cpp
)

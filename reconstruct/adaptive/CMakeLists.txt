add_library(kiln_reconstruct_adaptive OBJECT
  adaptive_plan.cpp
  error_estimate.cpp
  sample_allocation.cpp
)

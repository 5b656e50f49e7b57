add_library(kiln_reconstruct_filters OBJECT
  atrous.cpp
  auto.cpp
  bilateral.cpp
  box.cpp
  filter.cpp
  filter_io.cpp
  coarse_scale.cpp
  emission_edges.cpp
  nfor.cpp
  nlmeans.cpp
  plane_ops.cpp
  registry.cpp
)
# Floating-point compares (max, clamps) in the row loops of these filters may
# then be if-converted and vectorised; nothing here relies on FP exceptions.
# Neither option changes a result: each operation rounds as before.
set_source_files_properties(atrous.cpp bilateral.cpp nfor.cpp PROPERTIES COMPILE_OPTIONS
                            -fno-trapping-math)
# The patch distances take a square root per term: without errno it is one
# vector instruction, not a library call that stops the loop's vectorising.
set_source_files_properties(nlmeans.cpp PROPERTIES COMPILE_OPTIONS
                            "-fno-math-errno;-fno-trapping-math")

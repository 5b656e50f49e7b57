# Figures for people: the HTML comparison report and SVG plots.
add_library(kiln_report STATIC
  difference_crops.cpp
  report_html.cpp
  svg_plot.cpp
)
target_link_libraries(kiln_report PUBLIC kiln_render kiln_reconstruct)

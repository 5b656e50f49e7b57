// A log-log line plot as a self-contained SVG: the convergence and
// error-against-samples figures of the benchmarks.
#pragma once

#include <string>
#include <vector>

namespace kiln::cli {

// Text made safe inside XML/HTML elements and quoted attributes.
std::string escapeXml(const std::string& text);

// One line per name; ys[k][i] is series k at xs[i]. Non-positive values are
// left out of the axes' range.
std::string logLogPlotSVG(const std::vector<std::string>& names, const std::vector<double>& xs,
                          const std::vector<std::vector<double>>& ys, const std::string& xLabel,
                          const std::string& yLabel);

// One line per name with its own xs[k] and ys[k] (decade ticks on x).
std::string logLogCurvesSVG(const std::vector<std::string>& names,
                            const std::vector<std::vector<double>>& xs,
                            const std::vector<std::vector<double>>& ys, const std::string& xLabel,
                            const std::string& yLabel);

// One labelled point per entry (xs[i], ys[i]), log-log; non-positive values
// are left out.
std::string logLogScatterSVG(const std::vector<std::string>& labels, const std::vector<double>& xs,
                             const std::vector<double>& ys, const std::string& xLabel,
                             const std::string& yLabel);

}  // namespace kiln::cli

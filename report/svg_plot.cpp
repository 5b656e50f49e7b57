#include "report/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace kiln::cli {

std::string escapeXml(const std::string& in) {
  std::string o;
  for (char c : in) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else if (c == '"')
      o += "&quot;";
    else
      o += c;
  }
  return o;
}

namespace {

struct Series {
  std::string name;
  std::vector<double> xs, ys;
};

bool plottable(double x, double y) {
  return x > 0 && y > 0 && std::isfinite(x) && std::isfinite(y);
}

// The plot's frame and its log-log mapping from data to SVG coordinates:
// decades covering every plottable point (or the given x ticks' range).
struct LogAxes {
  double W = 720, H = 420, L = 70, R, T = 20, B = 50;
  double lx0, lx1, ly0, ly1;

  LogAxes(const std::vector<Series>& series, const std::vector<double>& xTicks, bool points)
      : R(points ? 40 : 230) {
    double xlo = 1e300, xhi = 0, ylo = 1e300, yhi = 0;
    for (const Series& s : series)
      for (size_t i = 0; i < s.xs.size(); ++i)
        if (plottable(s.xs[i], s.ys[i])) {
          xlo = std::min(xlo, s.xs[i]), xhi = std::max(xhi, s.xs[i]);
          ylo = std::min(ylo, s.ys[i]), yhi = std::max(yhi, s.ys[i]);
        }
    if (xhi <= 0) xlo = xhi = ylo = yhi = 1;
    lx0 = std::floor(std::log10(xlo));
    lx1 = std::max(lx0 + 1, std::ceil(std::log10(xhi)));
    if (!xTicks.empty()) lx0 = std::log10(xTicks.front()), lx1 = std::log10(xTicks.back());
    if (lx1 <= lx0) lx1 = lx0 + 1;
    ly0 = std::floor(std::log10(ylo));
    ly1 = std::max(ly0 + 1, std::ceil(std::log10(yhi)));
  }
  double X(double v) const { return L + (std::log10(v) - lx0) / (lx1 - lx0) * (W - L - R); }
  double Y(double v) const { return T + (ly1 - std::log10(v)) / (ly1 - ly0) * (H - T - B); }
};

// Decade grid lines on y; on x the given ticks, else decades; both labels.
void drawGrid(std::ostringstream& s, const LogAxes& ax, const std::vector<double>& xTicks,
              const std::string& xLabel, const std::string& yLabel) {
  const double L = ax.L, W = ax.W, R = ax.R, T = ax.T, H = ax.H, B = ax.B;
  for (double e = ax.ly0; e <= ax.ly1; ++e)
    s << "<line x1=\"" << L << "\" x2=\"" << W - R << "\" y1=\"" << ax.Y(std::pow(10, e))
      << "\" y2=\"" << ax.Y(std::pow(10, e)) << "\" stroke=\"#ddd\"/><text x=\"" << L - 6
      << "\" y=\"" << ax.Y(std::pow(10, e)) + 4 << "\" text-anchor=\"end\">1e" << int(e)
      << "</text>\n";
  std::vector<std::pair<double, std::string>> ticks;
  if (xTicks.empty()) {
    for (double e = ax.lx0; e <= ax.lx1; ++e)
      ticks.push_back({std::pow(10, e), "1e" + std::to_string(int(e))});
  } else {
    for (double t : xTicks) {
      std::ostringstream l;
      l << t;
      ticks.push_back({t, l.str()});
    }
  }
  for (const auto& [t, label] : ticks)
    s << "<line x1=\"" << ax.X(t) << "\" x2=\"" << ax.X(t) << "\" y1=\"" << T << "\" y2=\"" << H - B
      << "\" stroke=\"#eee\"/><text x=\"" << ax.X(t) << "\" y=\"" << H - B + 16
      << "\" text-anchor=\"middle\">" << label << "</text>\n";
  s << "<text x=\"" << (L + W - R) / 2 << "\" y=\"" << H - 12 << "\" text-anchor=\"middle\">"
    << xLabel << "</text>\n<text x=\"16\" y=\"" << (T + H - B) / 2
    << "\" transform=\"rotate(-90 16 " << (T + H - B) / 2 << ")\" text-anchor=\"middle\">" << yLabel
    << "</text>\n";
}

// Series k: labelled dots (`points`), or a polyline named in the legend.
void drawSeries(std::ostringstream& s, const LogAxes& ax, const Series& se, size_t k, bool points) {
  const char* colors[] = {"#d62728", "#1f77b4", "#2ca02c", "#9467bd",
                          "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};
  const char* col = colors[k % 8];
  if (points) {
    for (size_t i = 0; i < se.xs.size(); ++i)
      if (plottable(se.xs[i], se.ys[i]))
        s << "<circle cx=\"" << ax.X(se.xs[i]) << "\" cy=\"" << ax.Y(se.ys[i])
          << "\" r=\"5\" fill=\"" << col << "\"/><text x=\"" << ax.X(se.xs[i]) + 8 << "\" y=\""
          << ax.Y(se.ys[i]) + 4 << "\">" << escapeXml(se.name) << "</text>\n";
    return;
  }
  s << "<polyline fill=\"none\" stroke-width=\"2\" stroke=\"" << col << "\" points=\"";
  for (size_t i = 0; i < se.xs.size(); ++i)
    if (plottable(se.xs[i], se.ys[i])) s << ax.X(se.xs[i]) << "," << ax.Y(se.ys[i]) << " ";
  s << "\"/>\n<text x=\"" << ax.W - ax.R + 10 << "\" y=\"" << ax.T + 20 + 18 * double(k)
    << "\" fill=\"" << col << "\">" << escapeXml(se.name) << "</text>\n";
}

// The one plot: log-log axes over every series, decade grid lines (or the
// given x ticks), each series a polyline (`points`: labelled dots) with its
// name in the legend on the right.
std::string plot(const std::vector<Series>& series, const std::vector<double>& xTicks,
                 const std::string& xLabel, const std::string& yLabel, bool points) {
  const LogAxes ax(series, xTicks, points);
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << ax.W << "\" height=\"" << ax.H
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" "
       "fill=\"white\"/>\n";
  drawGrid(s, ax, xTicks, xLabel, yLabel);
  for (size_t k = 0; k < series.size(); ++k) drawSeries(s, ax, series[k], k, points);
  s << "</svg>\n";
  return s.str();
}

}  // namespace

std::string logLogPlotSVG(const std::vector<std::string>& names, const std::vector<double>& xs,
                          const std::vector<std::vector<double>>& ys, const std::string& xLabel,
                          const std::string& yLabel) {
  std::vector<Series> series;
  for (size_t k = 0; k < names.size(); ++k) series.push_back({names[k], xs, ys[k]});
  return plot(series, xs, xLabel, yLabel, false);
}

std::string logLogCurvesSVG(const std::vector<std::string>& names,
                            const std::vector<std::vector<double>>& xs,
                            const std::vector<std::vector<double>>& ys, const std::string& xLabel,
                            const std::string& yLabel) {
  std::vector<Series> series;
  for (size_t k = 0; k < names.size(); ++k) series.push_back({names[k], xs[k], ys[k]});
  return plot(series, {}, xLabel, yLabel, false);
}

std::string logLogScatterSVG(const std::vector<std::string>& labels, const std::vector<double>& xs,
                             const std::vector<double>& ys, const std::string& xLabel,
                             const std::string& yLabel) {
  std::vector<Series> series;
  for (size_t i = 0; i < labels.size(); ++i) series.push_back({labels[i], {xs[i]}, {ys[i]}});
  return plot(series, {}, xLabel, yLabel, true);
}

}  // namespace kiln::cli

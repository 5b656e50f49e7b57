// `kiln bench matrix`: every combination of sampler, sampling mode (uniform,
// adaptive) and filter over a list of spp, on each scene, against its
// reference: an equal-sample table, an equal-time table (each curve
// interpolated log-log at common times), and with --report an HTML report per
// scene. Printed, never asserted.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "bench/bench.h"
#include "pipeline/adaptive_render.h"
#include "reconstruct/filters/filter_io.h"
#include "render/core/error.h"
#include "report/report_html.h"
#include "report/svg_plot.h"

namespace kiln::cli {

namespace {

struct Point {
  double spp, seconds, relmse;
};

struct Curve {
  std::string name;
  std::vector<Point> points;
  RGBImage last;  // the image at the largest spp, for the report
};

// log relMSE linear in log seconds between the two points around t; NaN
// outside the curve's range.
double relmseAt(const Curve& c, double t) {
  std::vector<Point> p = c.points;
  std::sort(p.begin(), p.end(),
            [](const Point& a, const Point& b) { return a.seconds < b.seconds; });
  for (size_t i = 0; i + 1 < p.size(); ++i)
    if (p[i].seconds <= t && t <= p[i + 1].seconds) {
      if (p[i + 1].seconds == p[i].seconds) return std::min(p[i].relmse, p[i + 1].relmse);
      const double f = (std::log(t) - std::log(p[i].seconds)) /
                       (std::log(p[i + 1].seconds) - std::log(p[i].seconds));
      return std::exp(std::log(p[i].relmse) +
                      f * (std::log(p[i + 1].relmse) - std::log(p[i].relmse)));
    }
  if (p.size() == 1 && p[0].seconds == t) return p[0].relmse;
  return NAN;
}

std::string formatted(const char* fmt, double v) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

}  // namespace

// Every sampler x mode x filter over the spp list: a curve of relMSE
// against seconds each, with its image at the largest spp.
std::vector<Curve> measureCurves(const BenchMatrixArgs& a, const std::string& scenePath,
                                 const Scene* scene, const RGBImage& ref) {
  auto integrator = createIntegrator(scene->integratorType(), scene->integratorNode());
  std::vector<Curve> curves;
  auto curve = [&](const std::string& name) -> Curve& {
    for (Curve& c : curves)
      if (c.name == name) return c;
    curves.push_back({name, {}, {}});
    return curves.back();
  };
  std::vector<std::string> modes = {"uniform"};
  if (a.adaptive) modes.push_back("adaptive");
  for (const std::string& samplerName : a.samplers)
    for (const std::string& mode : modes)
      for (int spp : a.spps) {
        RenderOptions opt;
        opt.spp = spp;
        opt.threads = a.threads;
        if (mode == "uniform") {
          auto smp = createSampler(samplerName, 1, spp);
          Film film(scene->width(), scene->height());
          const RenderStats st = renderFilm(*scene, *integrator, *smp, film, opt);
          const Image img = filmToImage(film, {});
          for (const std::string& f : a.filters) {
            Curve& c = curve(samplerName + "/uniform/" + f);
            if (f == "box") {
              c.last = filmMean(film);
              c.points.push_back({double(spp), st.seconds, relMSE(c.last, ref)});
            } else {
              const FilterResult r = runFilter(img, f, {}, scenePath);
              c.last = rgbOf(r.color);
              c.points.push_back({double(spp), st.seconds + r.seconds, relMSE(c.last, ref)});
            }
          }
        } else {
          for (const std::string& f : a.filters) {
            // Guided by the filter's own error; the unfiltered image by its variance.
            AdaptiveSettings s;
            s.estimator = f == "box" ? "variance" : "filtered";
            s.filter = f == "box" ? "auto" : f;
            auto smp = createSampler(samplerName, 1, initialSpp(spp));
            Film film(scene->width(), scene->height());
            const AdaptiveRun run =
                renderAdaptive(*scene, *integrator, *smp, film, spp, 0, s, opt, scenePath, false);
            Curve& c = curve(samplerName + "/adaptive/" + f);
            c.last = f == "box" ? filmMean(film) : rgbOf(run.finalEstimate.filtered);
            c.points.push_back({double(spp), run.stats.seconds, relMSE(c.last, ref)});
          }
        }
        std::fprintf(stderr, "  %s %s %d spp done\n", samplerName.c_str(), mode.c_str(), spp);
      }
  return curves;
}

void equalSamplesTable(const BenchMatrixArgs& a, const std::vector<Curve>& curves,
                       std::ostringstream& html) {
  std::printf("\nequal samples: relMSE (seconds)\n%-32s", "method");
  html << "<h2>Equal samples: relMSE (seconds)</h2>\n<table><tr><th>method</th>";
  for (int spp : a.spps) {
    std::printf(" %20d", spp);
    html << "<th>" << spp << " spp</th>";
  }
  std::printf("\n");
  html << "</tr>\n";
  for (const Curve& c : curves) {
    std::printf("%-32s", c.name.c_str());
    html << "<tr><td>" << c.name << "</td>";
    for (const Point& p : c.points) {
      std::printf(" %11.4g (%6.2f)", p.relmse, p.seconds);
      html << "<td>" << formatted("%.4g", p.relmse) << " (" << formatted("%.2f", p.seconds)
           << " s)</td>";
    }
    std::printf("\n");
    html << "</tr>\n";
  }
  html << "</table>\n";
}

void equalTimeTable(const std::vector<Curve>& curves, std::ostringstream& html) {
  // Equal time: common times spanning what every curve covers, else the
  // whole range (curves then lack the times they do not reach).
  double lo = 0, hi = 1e300, all0 = 1e300, all1 = 0;
  for (const Curve& c : curves) {
    double cmin = 1e300, cmax = 0;
    for (const Point& p : c.points)
      cmin = std::min(cmin, p.seconds), cmax = std::max(cmax, p.seconds);
    lo = std::max(lo, cmin), hi = std::min(hi, cmax);
    all0 = std::min(all0, cmin), all1 = std::max(all1, cmax);
  }
  if (!(lo < hi)) lo = all0, hi = all1;
  std::vector<double> times;
  for (int i = 0; i < 5; ++i) times.push_back(lo * std::pow(hi / lo, i / 4.0));
  std::printf("\nequal time: relMSE at common seconds (log-log interpolation)\n%-32s", "method");
  html << "<h2>Equal time: relMSE at common seconds</h2>\n<p>Each curve interpolated "
          "linearly in log relMSE against log seconds; '-' where a curve does not reach that "
          "time.</p>\n<table><tr><th>method</th>";
  for (double t : times) {
    std::printf(" %10.3gs", t);
    html << "<th>" << formatted("%.3g", t) << " s</th>";
  }
  std::printf("\n");
  html << "</tr>\n";
  for (const Curve& c : curves) {
    std::printf("%-32s", c.name.c_str());
    html << "<tr><td>" << c.name << "</td>";
    for (double t : times) {
      const double v = relmseAt(c, t);
      std::printf(" %11s", formatted("%.4g", v).c_str());
      html << "<td>" << formatted("%.4g", v) << "</td>";
    }
    std::printf("\n");
    html << "</tr>\n";
  }
  html << "</table>\n";
}

void curvesPlot(const std::vector<Curve>& curves, std::ostringstream& html) {
  std::vector<std::string> names;
  std::vector<std::vector<double>> xs, ys;
  for (const Curve& c : curves) {
    names.push_back(c.name);
    xs.emplace_back();
    ys.emplace_back();
    for (const Point& p : c.points) xs.back().push_back(p.seconds), ys.back().push_back(p.relmse);
  }
  html << "<h2>relMSE against seconds, every method</h2>\n"
       << logLogCurvesSVG(names, xs, ys, "seconds", "relMSE");
}

void matrixReport(const BenchMatrixArgs& a, const std::string& scenePath, const RGBImage& ref,
                  std::vector<Curve>& curves, const std::ostringstream& html) {
  ReportData d;
  d.title = "kiln bench matrix: " + sceneNameOf(scenePath) + " at " +
            std::to_string(a.spps.back()) + " spp";
  d.reference = ref;
  d.metricNames = {"relmse", "psnr", "ssim"};
  for (Curve& c : curves) {
    const Point& p = c.points.back();
    d.images.push_back(
        {c.name, c.last, p.seconds, p.spp, {p.relmse, psnr(c.last, ref), ssim(c.last, ref)}});
  }
  d.extraHtml = html.str();
  const std::string dir = (std::filesystem::path(a.report) / sceneNameOf(scenePath)).string();
  writeReport(dir, d);
  std::printf("wrote %s/index.html\n", dir.c_str());
}

void runBenchMatrix(const BenchMatrixArgs& a) {
  for (const std::string& f : a.filters) createFilter(f);  // bad names fail first
  for (const std::string& s : a.samplers) createSampler(s, 0, 1);
  for (const std::string& scenePath : a.scenes) {
    const BenchScene measured = loadBenchScene(scenePath, a.defines, "", a.referenceSpp, a.threads);
    const RGBImage& ref = measured.reference;
    std::printf("scene %s, %dx%d\n", scenePath.c_str(), measured.scene->width(),
                measured.scene->height());
    std::vector<Curve> curves = measureCurves(a, scenePath, measured.scene.get(), ref);
    std::ostringstream html;
    equalSamplesTable(a, curves, html);
    equalTimeTable(curves, html);
    curvesPlot(curves, html);
    if (!a.report.empty()) matrixReport(a, scenePath, ref, curves, html);
    std::printf("\n");
  }
}

}  // namespace kiln::cli

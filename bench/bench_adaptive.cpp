// `kiln bench adaptive`: at equal total samples, uniform sampling against
// adaptive sampling with each error estimate, each with and without the
// reconstruction filter, against a reference. Printed, never asserted; writes
// the relMSE-against-samples plot as SVG.
#include <cstdio>
#include <filesystem>

#include "bench/bench.h"
#include "pipeline/adaptive_render.h"
#include "reconstruct/filters/filter_io.h"
#include "reconstruct/metrics/metrics.h"
#include "render/core/error.h"
#include "report/svg_plot.h"

namespace kiln::cli {

void runBenchAdaptive(const BenchAdaptiveArgs& a) {
  const BenchScene measured = loadBenchScene(a);
  const auto& scene = measured.scene;
  const RGBImage& ref = measured.reference;
  auto integrator = createIntegrator(scene->integratorType(), scene->integratorNode());
  AdaptiveSettings base = a.adapt.settings;
  base.filter = a.filter;

  std::vector<std::string> names = {"uniform", "uniform+" + a.filter};
  for (const std::string& e : a.estimators) {
    checkErrorEstimator(e);
    names.push_back("adaptive-" + e);
    names.push_back("adaptive-" + e + "+" + a.filter);
  }
  std::vector<std::vector<double>> err(names.size());
  std::vector<double> spps;
  std::printf("scene %s, %dx%d, filter %s\n", a.scene.c_str(), scene->width(), scene->height(),
              a.filter.c_str());
  std::printf("%6s %-30s %12s %12s %9s\n", "spp", "method", "relMSE", "estimated", "seconds");
  for (int spp : a.spps) {
    spps.push_back(spp);
    // Uniform, then its filtered version.
    RenderOptions opt;
    opt.spp = spp;
    opt.threads = a.threads;
    auto smp = createSampler("independent", 1, spp);
    Film uniform(scene->width(), scene->height());
    const RenderStats us = renderFilm(*scene, *integrator, *smp, uniform, opt);
    const Image uimg = filmToImage(uniform, {});
    const FilterResult uf = runFilter(uimg, a.filter, {}, "uniform");
    err[0].push_back(relMSE(filmMean(uniform), ref));
    err[1].push_back(relMSE(rgbOf(uf.color), ref));
    std::printf("%6d %-30s %12.4g %12s %9.2f\n", spp, names[0].c_str(), err[0].back(), "-",
                us.seconds);
    std::printf("%6d %-30s %12.4g %12s %9.2f\n", spp, names[1].c_str(), err[1].back(), "-",
                us.seconds + uf.seconds);
    for (size_t k = 0; k < a.estimators.size(); ++k) {
      AdaptiveSettings s = base;
      s.estimator = a.estimators[k];
      auto asmp = createSampler("independent", 1, initialSpp(spp));
      Film film(scene->width(), scene->height());
      const AdaptiveRun run =
          renderAdaptive(*scene, *integrator, *asmp, film, spp, 0, s, opt, a.scene, false);
      const size_t i = 2 + 2 * k;
      err[i].push_back(relMSE(filmMean(film), ref));
      std::printf("%6d %-30s %12.4g %12s %9.2f\n", spp, names[i].c_str(), err[i].back(), "-",
                  run.stats.seconds);
      double extra = 0;
      Plane filtered = run.finalEstimate.filtered;
      if (s.estimator != "filtered") {
        const FilterResult r = runFilter(filmToImage(film, {}), a.filter, {}, "adaptive");
        filtered = r.color;
        extra = r.seconds;
      }
      err[i + 1].push_back(relMSE(rgbOf(filtered), ref));
      std::printf("%6d %-30s %12.4g %12.4g %9.2f\n", spp, names[i + 1].c_str(), err[i + 1].back(),
                  meanError(run.finalEstimate.error), run.stats.seconds + extra);
    }
  }
  std::printf("\nrelMSE ratio uniform+%s / adaptive+%s:\n", a.filter.c_str(), a.filter.c_str());
  for (size_t j = 0; j < spps.size(); ++j) {
    std::printf("%6g", spps[j]);
    for (size_t k = 0; k < a.estimators.size(); ++k)
      std::printf("  %s %.3g", a.estimators[k].c_str(), err[1][j] / err[3 + 2 * k][j]);
    std::printf("\n");
  }
  if (!a.svg.empty()) {
    writeTextFile(a.svg, logLogPlotSVG(names, spps, err, "average samples per pixel", "relMSE"));
    std::printf("wrote %s\n", a.svg.c_str());
  }
}

}  // namespace kiln::cli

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
#include "reconstruct/metrics/regions.h"
#include "render/core/error.h"
#include "report/svg_plot.h"

namespace kiln::cli {

namespace {

// One bench's methods (uniform, then each estimator's adaptive run, each
// alone and filtered) and their relMSE at each budget.
struct AdaptiveBench {
  const BenchAdaptiveArgs& a;
  const Scene& scene;
  const Integrator& integrator;
  const RGBImage& ref;
  RegionMasks regions;
  std::vector<std::string> names;
  std::vector<std::vector<double>> err;

  // Records method i's image and prints its figures: relMSE, on the bright
  // region relMSE and the energy kept; `estimated` < 0: no estimate.
  void row(int spp, size_t i, const RGBImage& image, double estimated, double seconds) {
    err[i].push_back(relMSE(image, ref));
    std::printf("%6d %-30s %12.4g %13.4g %11.3f", spp, names[i].c_str(), err[i].back(),
                relMSE(image, ref, regions.bright), keptEnergy(image, ref, regions.bright));
    if (estimated < 0)
      std::printf(" %12s %9.2f\n", "-", seconds);
    else
      std::printf(" %12.4g %9.2f\n", estimated, seconds);
  }

  // Uniform sampling at `spp`, then its filtered version.
  void uniform(int spp, const RenderOptions& opt) {
    auto smp = createSampler("independent", 1, spp);
    Film film(scene.width(), scene.height());
    const RenderStats us = renderFilm(scene, integrator, *smp, film, opt);
    const FilterResult uf = runFilter(filmToImage(film, {}), a.filter, {}, "uniform");
    row(spp, 0, filmMean(film), -1, us.seconds);
    row(spp, 1, rgbOf(uf.color), -1, us.seconds + uf.seconds);
  }

  // Adaptive sampling with estimator k to `spp` on average, then filtered
  // (the filtered estimate's own output where it filtered already).
  void adaptive(int spp, size_t k, const AdaptiveSettings& base, const RenderOptions& opt) {
    AdaptiveSettings s = base;
    s.estimator = a.estimators[k];
    auto smp = createSampler("independent", 1, initialSpp(spp));
    Film film(scene.width(), scene.height());
    const AdaptiveRun run =
        renderAdaptive(scene, integrator, *smp, film, spp, 0, s, opt, a.scene, false);
    const size_t i = 2 + 2 * k;
    row(spp, i, filmMean(film), -1, run.stats.seconds);
    double extra = 0;
    Plane filtered = run.finalEstimate.filtered;
    if (s.estimator != "filtered") {
      const FilterResult r = runFilter(filmToImage(film, {}), a.filter, {}, "adaptive");
      filtered = r.color;
      extra = r.seconds;
    }
    row(spp, i + 1, rgbOf(filtered), meanError(run.finalEstimate.error), run.stats.seconds + extra);
  }

  void printRatios(const std::vector<double>& spps) const {
    std::printf("\nrelMSE ratio uniform+%s / adaptive+%s:\n", a.filter.c_str(), a.filter.c_str());
    for (size_t j = 0; j < spps.size(); ++j) {
      std::printf("%6g", spps[j]);
      for (size_t k = 0; k < a.estimators.size(); ++k)
        std::printf("  %s %.3g", a.estimators[k].c_str(), err[1][j] / err[3 + 2 * k][j]);
      std::printf("\n");
    }
  }
};

}  // namespace

void runBenchAdaptive(const BenchAdaptiveArgs& a) {
  const BenchScene measured = loadBenchScene(a);
  const auto& scene = measured.scene;
  auto integrator = createIntegrator(scene->integratorType(), scene->integratorNode());
  AdaptiveSettings base = a.adapt.settings;
  base.filter = a.filter;
  AdaptiveBench bench{a,  *scene, *integrator, measured.reference, regionMasks(measured.reference),
                      {}, {}};
  bench.names = {"uniform", "uniform+" + a.filter};
  for (const std::string& e : a.estimators) {
    checkErrorEstimator(e);
    bench.names.push_back("adaptive-" + e);
    bench.names.push_back("adaptive-" + e + "+" + a.filter);
  }
  bench.err.resize(bench.names.size());
  std::vector<double> spps;
  std::printf("scene %s, %dx%d, filter %s\n", a.scene.c_str(), scene->width(), scene->height(),
              a.filter.c_str());
  std::printf("%6s %-30s %12s %13s %11s %12s %9s\n", "spp", "method", "relMSE", "bright relMSE",
              "bright kept", "estimated", "seconds");
  for (int spp : a.spps) {
    spps.push_back(spp);
    RenderOptions opt;
    opt.spp = spp;
    opt.threads = a.threads;
    bench.uniform(spp, opt);
    for (size_t k = 0; k < a.estimators.size(); ++k) bench.adaptive(spp, k, base, opt);
  }
  bench.printRatios(spps);
  if (!a.svg.empty()) {
    writeTextFile(
        a.svg, logLogPlotSVG(bench.names, spps, bench.err, "average samples per pixel", "relMSE"));
    std::printf("wrote %s\n", a.svg.c_str());
  }
}

}  // namespace kiln::cli

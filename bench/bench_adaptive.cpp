// `kiln bench adaptive`: at equal total samples, uniform sampling against
// adaptive sampling with each error estimate, each with and without the
// reconstruction filter, against a reference. Printed, never asserted; writes
// the relMSE-against-samples plot as SVG.
#include <algorithm>
#include <cmath>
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

  // Per method, sums over the seeds of one budget's figures.
  struct Sums {
    double rel = 0, bright = 0, kept = 0, estimated = 0, seconds = 0;
    double lo = INFINITY, hi = 0;
    bool hasEstimate = false;
  };
  std::vector<Sums> sums;

  // Adds method i's image to this budget's sums: relMSE, on the bright region
  // relMSE and the energy kept; `estimated` < 0: no estimate.
  void add(size_t i, const RGBImage& image, double estimated, double seconds) {
    Sums& t = sums[i];
    const double r = relMSE(image, ref);
    t.rel += r;
    t.lo = std::min(t.lo, r);
    t.hi = std::max(t.hi, r);
    t.bright += relMSE(image, ref, regions.bright);
    t.kept += keptEnergy(image, ref, regions.bright);
    t.seconds += seconds;
    if (estimated >= 0) {
      t.estimated += estimated;
      t.hasEstimate = true;
    }
  }

  // Prints this budget's rows (means over the seeds) and records each
  // method's mean relMSE.
  void rows(int spp) {
    const double n = a.seeds;
    for (size_t i = 0; i < names.size(); ++i) {
      const Sums& t = sums[i];
      err[i].push_back(t.rel / n);
      std::printf("%6d %-30s %12.4g", spp, names[i].c_str(), t.rel / n);
      if (a.seeds > 1) std::printf(" %10.4g %10.4g", t.lo, t.hi);
      std::printf(" %13.4g %11.3f", t.bright / n, t.kept / n);
      if (t.hasEstimate)
        std::printf(" %12.4g %9.2f\n", t.estimated / n, t.seconds / n);
      else
        std::printf(" %12s %9.2f\n", "-", t.seconds / n);
    }
  }

  // Uniform sampling at `spp`, then its filtered version.
  void uniform(int spp, uint64_t seed, const RenderOptions& opt) {
    auto smp = createSampler("independent", seed, spp);
    Film film(scene.width(), scene.height());
    const RenderStats us = renderFilm(scene, integrator, *smp, film, opt);
    const FilterResult uf = runFilter(filmToImage(film, {}), a.filter, {}, "uniform");
    add(0, filmMean(film), -1, us.seconds);
    add(1, rgbOf(uf.color), -1, us.seconds + uf.seconds);
  }

  // Adaptive sampling with estimator k to `spp` on average, then filtered
  // (the filtered estimate's own output where it filtered already).
  void adaptive(int spp, uint64_t seed, size_t k, const AdaptiveSettings& base,
                const RenderOptions& opt) {
    AdaptiveSettings s = base;
    s.estimator = a.estimators[k];
    auto smp = createSampler("independent", seed, initialSpp(spp));
    Film film(scene.width(), scene.height());
    const AdaptiveRun run =
        renderAdaptive(scene, integrator, *smp, film, spp, 0, s, opt, a.scene, false);
    const size_t i = 2 + 2 * k;
    add(i, filmMean(film), -1, run.stats.seconds);
    double extra = 0;
    Plane filtered = run.finalEstimate.filtered;
    if (s.estimator != "filtered") {
      const FilterResult r = runFilter(filmToImage(film, {}), a.filter, {}, "adaptive");
      filtered = r.color;
      extra = r.seconds;
    }
    add(i + 1, rgbOf(filtered), meanError(run.finalEstimate.error), run.stats.seconds + extra);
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
                      {}, {},     {}};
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
  if (a.seeds > 1)
    std::printf("means over seeds 1-%d (min and max of relMSE beside them)\n", a.seeds);
  std::printf("%6s %-30s %12s", "spp", "method", "relMSE");
  if (a.seeds > 1) std::printf(" %10s %10s", "min", "max");
  std::printf(" %13s %11s %12s %9s\n", "bright relMSE", "bright kept", "estimated", "seconds");
  for (int spp : a.spps) {
    spps.push_back(spp);
    RenderOptions opt;
    opt.spp = spp;
    opt.threads = a.threads;
    bench.sums.assign(bench.names.size(), {});
    for (int seed = 1; seed <= a.seeds; ++seed) {
      bench.uniform(spp, uint64_t(seed), opt);
      for (size_t k = 0; k < a.estimators.size(); ++k)
        bench.adaptive(spp, uint64_t(seed), k, base, opt);
    }
    bench.rows(spp);
  }
  bench.printRatios(spps);
  if (!a.svg.empty()) {
    writeTextFile(
        a.svg, logLogPlotSVG(bench.names, spps, bench.err, "average samples per pixel", "relMSE"));
    std::printf("wrote %s\n", a.svg.c_str());
  }
}

}  // namespace kiln::cli

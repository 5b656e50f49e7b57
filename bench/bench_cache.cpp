// `kiln bench cache`: path tracing against the irradiance cache (alone and
// followed by a reconstruction filter) at equal wall time over a range of
// budgets, against a reference: relMSE, record count, priming and lookup
// time. Printed, never asserted.
#include <chrono>
#include <cstdio>

#include "bench/bench.h"
#include "pipeline/cache_options.h"
#include "reconstruct/filters/filter_io.h"
#include "render/integrators/renderer.h"
#include "render/samplers/sampler.h"
#include "report/svg_plot.h"

namespace kiln::cli {

namespace {

double secondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// Lookups per second at the first diffuse hits through every pixel centre
// (the tracing done beforehand, so only the lookups are timed).
double lookupsPerSecond(const Scene& scene, const IrradianceCacheIntegrator& ic) {
  std::vector<FirstHit> hits;
  IndependentSampler sampler(7, 1);
  for (int y = 0; y < scene.height(); ++y)
    for (int x = 0; x < scene.width(); ++x) {
      sampler.startSample(uint32_t(y * scene.width() + x), 0);
      const auto f = firstNonDeltaHit(scene, scene.camera().generateRay(x + 0.5f, y + 0.5f),
                                      sampler, ic.maxDepth);
      if (f && f->diffuse) hits.push_back(*f);
    }
  const auto t = std::chrono::steady_clock::now();
  float sink = 0;
  for (const FirstHit& f : hits) sink += ic.cache()->lookup(f.hit.p, f.n).weightSum;
  const double s = secondsSince(t);
  if (sink < 0) std::printf("%g\n", double(sink));  // keeps the loop from being optimised away
  return s > 0 ? double(hits.size()) / s : 0;
}

}  // namespace

void runBenchCache(const BenchCacheArgs& a) {
  const BenchScene measured = loadBenchScene(a);
  const auto& scene = measured.scene;
  const RGBImage& ref = measured.reference;
  const auto defines = parseDefines(a.defines);
  auto ic = createCacheIntegrator(scene->integratorNode());
  const PathIntegrator& path = ic->path();
  auto sampler = createSampler("independent", 1, 1);
  std::printf(
      "scene %s, %dx%d, filter %s; equal time: path gets the ic run's priming + render "
      "seconds (its relMSE scaled to exactly that time)\n",
      a.scene.c_str(), scene->width(), scene->height(), a.filter.c_str());
  std::printf("%6s %8s %8s %8s %12s %10s %8s %8s %12s %12s %8s %12s %8s %10s\n", "budget",
              "records", "prime s", "render s", "ic relMSE", "lookups/s", "path spp", "path s",
              "path relMSE", "at equal t", "ratio", "ic+filter", "ratio", "filter s");
  std::vector<double> secs[3], errs[3];
  for (int b : a.budgets) {
    const CacheFileInfo info = cacheInfoFor(*scene, a.scene, defines, ic->maxDepth, b, 1);
    const auto t0 = std::chrono::steady_clock::now();
    const PreparedCache pc =
        prepareCache(*scene, *ic, a.cache, "", info, a.threads, false, nullptr);
    Film icFilm(scene->width(), scene->height());
    RenderOptions opt;
    opt.spp = b;
    opt.threads = a.threads;
    const RenderStats icStats = renderFilm(*scene, *ic, *sampler, icFilm, opt);
    const double icSeconds = secondsSince(t0);
    const double icErr = relMSE(filmMean(icFilm), ref);
    const FilterResult fr = runFilter(filmToImage(icFilm, {}), a.filter, {}, "ic render");
    const double filtErr = relMSE(rgbOf(fr.color), ref);

    Film pathFilm(scene->width(), scene->height());
    RenderOptions popt;
    popt.spp = 1 << 20;
    popt.threads = a.threads;
    popt.timeLimit = icSeconds;
    const RenderStats pst = renderFilm(*scene, path, *sampler, pathFilm, popt);
    // Path tracing stops at a wave boundary, so its time differs from the ic
    // run's; relMSE of an unbiased estimator falls as 1/time, so its error at
    // exactly equal time is the measured one times (its seconds / the ic run's).
    const double pathMeasured = relMSE(filmMean(pathFilm), ref);
    const double pathErr = pathMeasured * pst.seconds / icSeconds;
    const double pathSpp = double(pst.samples) / (double(scene->width()) * scene->height());
    std::printf(
        "%6d %8zu %8.3f %8.3f %12.4g %10.3g %8.1f %8.3f %12.4g %12.4g %8.2f %12.4g %8.2f %10.3f\n",
        b, pc.cache->records().size(), pc.priming.seconds, icStats.seconds, icErr,
        lookupsPerSecond(*scene, *ic), pathSpp, pst.seconds, pathMeasured, pathErr, pathErr / icErr,
        filtErr, pathErr / filtErr, fr.seconds);
    std::fflush(stdout);
    secs[0].push_back(icSeconds);
    errs[0].push_back(pathErr);
    secs[1].push_back(icSeconds);
    errs[1].push_back(icErr);
    secs[2].push_back(icSeconds + fr.seconds);
    errs[2].push_back(filtErr);
  }
  if (!a.svg.empty()) {
    writeTextFile(a.svg, logLogCurvesSVG({"path (equal time)", "ic", "ic + " + a.filter},
                                         {secs[0], secs[1], secs[2]}, {errs[0], errs[1], errs[2]},
                                         "seconds", "relMSE"));
    std::printf("plot -> %s\n", a.svg.c_str());
  }
}

}  // namespace kiln::cli

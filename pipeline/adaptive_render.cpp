#include "pipeline/adaptive_render.h"

#include <chrono>
#include <cstdio>

#include "reconstruct/filters/filter.h"
#include "render/io/image_io.h"

namespace kiln {

namespace {
void addStats(RenderStats& sum, const RenderStats& s) {
  sum.seconds += s.seconds;
  sum.samples += s.samples;
  sum.rays += s.rays;
  sum.rejected += s.rejected;
  sum.outOfRange += s.outOfRange;
  sum.stoppedEarly = sum.stoppedEarly || s.stoppedEarly;
}

double averageTaken(const Film& film) {
  return double(film.takenSamples()) / (double(film.width()) * film.height());
}
}  // namespace

AdaptiveRun renderAdaptive(const Scene& scene, const Integrator& integrator, const Sampler& sampler,
                           Film& film, double budget, double targetError, const AdaptiveSettings& s,
                           RenderOptions opt, const std::string& name, bool printPasses) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  const double timeLimit = opt.timeLimit;
  auto elapsed = [&] { return std::chrono::duration<double>(clock::now() - start).count(); };
  auto cancelled = [&] { return opt.cancel && opt.cancel->load(); };

  AdaptiveRun run;
  opt.spp = initialSpp(budget);
  opt.samplesPerPixel = nullptr;
  addStats(run.stats, renderFilm(scene, integrator, sampler, film, opt));
  if (printPasses)
    std::printf("kiln render: pass 1: %d spp uniform, %.2f s\n", opt.spp, run.stats.seconds);
  for (double target : passTargets(budget)) {
    if (run.stats.stoppedEarly || cancelled()) break;
    if (timeLimit > 0 && elapsed() >= timeLimit) {
      run.stats.stoppedEarly = true;
      break;
    }
    const Image img = filmToImage(film, {});
    film = filmFromImage(img, name);
    const PassPlan plan = planNextPass(img, target, s, name);
    AdaptivePassInfo info;
    info.sppBefore = averageTaken(film);
    info.targetSpp = target;
    info.estimatedError = meanError(plan.estimate.error);
    if (targetError > 0 && info.estimatedError <= targetError) {
      run.targetMet = true;
      run.passes.push_back(info);
      break;
    }
    opt.samplesPerPixel = &plan.map.samples;
    opt.timeLimit = timeLimit > 0 ? std::max(1e-3, timeLimit - elapsed()) : 0;
    const RenderStats st = renderFilm(scene, integrator, sampler, film, opt);
    addStats(run.stats, st);
    info.seconds = st.seconds;
    run.passes.push_back(info);
    if (printPasses)
      std::printf(
          "kiln render: pass %zu: estimated relMSE %.4g at %.3g spp, %.2f s -> %.3g spp%s\n",
          run.passes.size() + 1, info.estimatedError, info.sppBefore, st.seconds,
          averageTaken(film), st.stoppedEarly ? " (stopped early)" : "");
  }
  run.finalEstimate =
      estimatePixelError(filmToImage(film, {}), s.estimator, s.filter, s.filterParams, name);
  if (targetError > 0 && meanError(run.finalEstimate.error) <= targetError) run.targetMet = true;
  run.stats.seconds = elapsed();
  return run;
}

}  // namespace kiln

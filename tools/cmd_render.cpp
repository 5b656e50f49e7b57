// `kiln render`: scene in, multi-layer EXR of per-pixel statistics out. The
// work is the pipeline's RenderSession (pipeline/render_session.h); this
// file is its command line and its summary.
#include <cstdio>
#include <memory>

#include "pipeline/defines.h"
#include "pipeline/render_session.h"
#include "reconstruct/filters/filter.h"
#include "render/core/progress.h"
#include "render/integrators/integrator.h"
#include "render/samplers/sampler.h"
#include "tools/commands.h"
#include "tools/option_groups.h"

namespace kiln::cli {

namespace {

struct RenderArgs {
  RenderRequest request;
  std::vector<std::string> defines;
  AdaptiveArgs adapt;
  bool quiet = false;
};

// Finite samples too bright for the film (kFilmValueLimit) are counted apart
// from NaN/Inf: a scene problem, not an integrator's.
std::string outOfRangeNote(uint64_t n) {
  if (n == 0) return "";
  return ", " + std::to_string(n) +
         " samples beyond +-2^51 dropped (radiance too large for the film)";
}

void printSummary(const RenderRequest& r, const RenderReport& rep) {
  const RenderStats& st = rep.stats;
  if (!rep.filter.empty())
    std::printf("kiln render: filtered with %s in %.3f s\n", rep.filter.c_str(), rep.filterSeconds);
  const double secs = std::max(st.seconds, 1e-9);
  std::printf(
      "kiln render: %dx%d, %.4g spp%s, %s, %.2f s, %.3g samples/s, %.3g rays/s, %llu NaN/Inf "
      "samples dropped%s -> %s\n",
      rep.width, rep.height, rep.averageSpp, st.stoppedEarly ? " (stopped early)" : "",
      rep.integrator.c_str(), st.seconds, double(st.samples) / secs, double(st.rays) / secs,
      (unsigned long long)(st.rejected - st.outOfRange), outOfRangeNote(st.outOfRange).c_str(),
      r.output.c_str());
  if (st.mltNormalisation > 0) {
    const std::string what = st.mltPilotSpp > 0 ? "the mean of L w, w from a " +
                                                      std::to_string(st.mltPilotSpp) + "-spp pilot"
                                                : "mean image luminance";
    std::printf(
        "kiln render: %s normalisation b (%s) %.6g +- %.2g from the bootstrap and large steps; "
        "the passes were scaled by %.6g on average\n",
        rep.integrator.c_str(), what.c_str(), st.mltNormalisation, st.mltNormalisationError,
        st.mltPassNormalisation);
  }
  if (rep.cache)
    std::printf(
        "kiln render: irradiance cache: %zu records (%s), kappa %.3g, fallback to path tracing "
        "at %.2f%% of diffuse lookups\n",
        rep.cacheRecords,
        rep.cacheLoaded ? ("loaded from " + r.cacheFile).c_str()
                        : ("primed in " + std::to_string(rep.cachePrimingSeconds) + " s").c_str(),
        rep.cacheKappa, 100 * rep.cacheFallbackRate);
  if (rep.adaptive)
    std::printf("kiln render: adaptive (%s), estimated relMSE %.4g%s\n", rep.adaptiveError.c_str(),
                rep.estimatedRelMSE,
                r.targetError > 0 ? (rep.targetMet ? " (target met)" : " (target not met)") : "");
  if (st.stoppedEarly && rep.tileByTile)
    std::fprintf(stderr,
                 "kiln: warning: stopped early at %.4g spp on average; the tiles it finished have "
                 "%d, the rest fewer or none\n",
                 rep.averageSpp, rep.sceneSpp);
  else if (st.stoppedEarly && !r.adaptive && r.sampleMap.empty() && st.completedSpp < rep.sceneSpp)
    std::fprintf(stderr, "kiln: warning: stopped after %d of %d spp; some pixels have more\n",
                 st.completedSpp, rep.sceneSpp);
  else if (st.stoppedEarly)
    std::fprintf(stderr, "kiln: warning: stopped early at %.4g spp on average\n", rep.averageSpp);
  if (!rep.checkpoint.empty())
    std::fprintf(stderr, "kiln: resume with: kiln render %s --resume %s -o %s\n", r.scene.c_str(),
                 rep.checkpoint.c_str(), r.output.c_str());
}

void runRender(RenderArgs& a) {
  // First, so that Ctrl-C during scene loading already means "stop and keep".
  const std::atomic<bool>& interrupted = installInterruptHandler();
  RenderRequest& r = a.request;
  r.defines = parseDefines(a.defines);
  r.adaptiveSettings = a.adapt.settings;
  r.progress = !a.quiet && Progress::stderrIsTerminal();
  const RenderReport report = renderScene(r, &interrupted);
  printSummary(r, report);
  if (interrupted.load())
    throw Interrupted("interrupted; " + r.output + " holds what was rendered");
}

}  // namespace

void addRenderCommand(CLI::App& app) {
  const auto [cmd, args] = addCommand<RenderArgs>(
      app, "render",
      "Render a Mitsuba 3 XML scene to a multi-layer EXR: beauty (R,G,B), variance of the mean, "
      "half buffers A/B, spp, and albedo/N/Z features with their own statistics.");
  RenderRequest& r = args->request;
  addSceneOptions(cmd, r.scene, args->defines);
  addOutputOption(cmd, r.output, "Output EXR path");
  cmd->add_option("--spp", r.spp, "Samples per pixel (overrides the scene's sample_count)")
      ->check(CLI::Range(1, 1 << 24));
  const std::string names = joinNames(integratorNames());
  cmd->add_option("--integrator", r.integrator,
                  "Estimator: " + names +
                      ", ic (path tracing with the irradiance cache at the first diffuse bounce); "
                      "overrides the scene's integrator type");
  cmd->add_flag("--irradiance-cache", r.irradianceCache, "The same as --integrator ic");
  cmd->add_option("--cache", r.cacheFile,
                  "Use this irradiance cache (from kiln cache build) instead of priming one; "
                  "implies --integrator ic");
  addCacheOptions(cmd, r.cache, true);
  const std::string snames = joinNames(samplerNames());
  cmd->add_option("--sampler", r.sampler,
                  "Sample pattern: " + snames + ", or best (" + kBestSampler +
                      ": the least error per second on every shared scene that ranks the samplers, "
                      "docs/speed.md); "
                      "overrides the scene's sampler")
      ->transform([](std::string name) { return name == "best" ? kBestSampler : name; });
  addThreadsOption(cmd, r.threads);
  addSeedOption(cmd, r.seed);
  cmd->add_option("--rfilter", r.rfilter, "Pixel filter: box, tent or gaussian (overrides)");
  cmd->add_option("--time-limit", r.timeLimit,
                  "Stop after this many seconds and write what was rendered")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--png", r.png, "Also write a tone-mapped sRGB PNG here");
  cmd->add_option("--exposure", r.exposure, "Exposure in stops for --png (default 0)");
  cmd->add_option(
      "--samples", r.samples,
      "Also write every sample as a deep EXR here (see docs/film.md: the per-sample stream)");
  cmd->add_option("--rr-threshold", r.rrThreshold,
                  "The lecture's Russian roulette: when the path weight drops below this, "
                  "continue with probability weight/threshold")
      ->check(CLI::PositiveNumber);
  const std::string fnames = joinNames(filterNames());
  cmd->add_option("--filter", r.filter,
                  "Reconstruct in the same process with this filter (" + fnames +
                      "); the EXR then holds the filtered R,G,B and error.R/G/B");
  cmd->add_option("--param", r.filterParams, "Parameter key=value for --filter (repeatable)");
  cmd->add_flag("--adaptive", r.adaptive,
                "Adaptive sampling: a uniform first pass, then passes that double the average "
                "spp up to --budget, each putting samples where the estimated error is");
  cmd->add_option("--budget", r.budget,
                  "Average spp an adaptive render ends at (default: --spp or the scene's)")
      ->check(CLI::Range(1.0, double(1 << 24)));
  cmd->add_option("--target-error", r.targetError,
                  "Stop an adaptive render once its estimated relMSE is at most this")
      ->check(CLI::PositiveNumber);
  addAdaptiveOptions(cmd, args->adapt, false);
  cmd->add_option("--sample-map", r.sampleMap,
                  "Take each pixel's sample count from this map (written by kiln adapt)");
  cmd->add_option("--accumulate", r.accumulate,
                  "Add the new samples to this earlier render's statistics (its sampler, seed "
                  "and sample indices continue)");
  cmd->add_option("--checkpoint-every", r.checkpointEvery,
                  "Every this many seconds, write the EXR so far and OUT.ckpt (the exact state), "
                  "so a killed render loses at most this much")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--resume", r.resume,
                  "Continue an interrupted uniform render from its OUT.ckpt, bitwise as if it "
                  "had not stopped");
  cmd->add_option("--shard", r.shard,
                  "Render only the I-th of N disjoint parts of the samples (I = 0..N-1): samples "
                  "[I*spp/N, (I+1)*spp/N) of every pixel, or with --sample-map its I-th share of "
                  "each pixel's count; also writes OUT.kfilm, the exact state kiln merge reads");
  cmd->add_option("--samples-from", r.samplesFrom,
                  "Render only sample indices from this one (with --samples-to; default 0)")
      ->check(CLI::Range(int64_t(0), int64_t(1) << 40));
  cmd->add_option("--samples-to", r.samplesTo,
                  "... up to, not including, this one (default: --spp or the scene's)")
      ->check(CLI::Range(int64_t(1), int64_t(1) << 40));
  addQuietFlag(cmd, args->quiet);
  addExrCompressionOption(cmd);
  addAovsOption(cmd);
  // What cannot be combined (each pair is refused both ways).
  auto opt = [cmd](const char* name) { return cmd->get_option(name); };
  opt("--budget")->needs(opt("--adaptive"));
  opt("--target-error")->needs(opt("--adaptive"));
  // --adaptive renders every pass in one process: staged passes, resumes,
  // kept samples and shards are for uniform renders.
  for (const char* other : {"--sample-map", "--accumulate", "--resume", "--checkpoint-every",
                            "--samples", "--shard", "--samples-from", "--samples-to"})
    opt("--adaptive")->excludes(opt(other));
  // --resume continues the render (and the shard) its checkpoint holds.
  for (const char* other :
       {"--sample-map", "--accumulate", "--shard", "--samples-from", "--samples-to", "--samples"})
    opt("--resume")->excludes(opt(other));
  // --samples keeps samples in memory only.
  opt("--samples")->excludes(opt("--checkpoint-every"));
  // A uniform range starts where it says; with a sample map, use --shard.
  for (const char* range : {"--samples-from", "--samples-to"})
    for (const char* other : {"--shard", "--sample-map", "--accumulate"})
      opt(range)->excludes(opt(other));
  cmd->callback([args] { runRender(*args); });
}

}  // namespace kiln::cli

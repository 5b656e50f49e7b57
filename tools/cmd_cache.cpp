// `kiln cache build`: primes an irradiance cache for a scene and writes it
// as a .kic file that `kiln render --cache` reuses across renders and shards.
#include <cstdio>
#include <memory>

#include "pipeline/cache_options.h"
#include "pipeline/defines.h"
#include "render/core/error.h"
#include "render/core/progress.h"
#include "render/io/image_io.h"
#include "tools/commands.h"
#include "tools/option_groups.h"

namespace kiln::cli {

namespace {

struct CacheBuildArgs {
  std::string scene, output;
  std::vector<std::string> defines;
  int spp = 0, threads = 0;
  int64_t seed = -1;
  bool quiet = false;
  CacheArgs cache;
};

void runCacheBuild(const CacheBuildArgs& a) {
  const std::atomic<bool>& interrupted = installInterruptHandler();
  checkWritable(a.output);
  SceneOverrides ov;
  ov.defines = parseDefines(a.defines);
  ov.spp = a.spp;
  auto scene = Scene::load(a.scene, ov);
  for (const std::string& w : scene->warnings())
    std::fprintf(stderr, "kiln: warning: %s\n", w.c_str());
  auto ic = createCacheIntegrator(scene->integratorNode());
  const uint64_t seed = a.seed >= 0 ? uint64_t(a.seed) : scene->samplerSeed();
  const CacheFileInfo info =
      cacheInfoFor(*scene, a.scene, ov.defines, ic->maxDepth, scene->spp(), seed);
  const PreparedCache pc = prepareCache(*scene, *ic, a.cache, "", info, a.threads,
                                        !a.quiet && Progress::stderrIsTerminal(), &interrupted);
  writeCacheFile(*pc.cache, info, a.output);
  const CacheSettings& s = pc.cache->settings();
  std::printf(
      "kiln cache: %zu records for %dx%d at %d spp (kappa %.3g, max radius %.3g px, %d rays per "
      "record), primed in %.2f s with %.3g rays -> %s\n",
      pc.priming.records, info.width, info.height, info.spp, double(s.kappa),
      double(s.maxRadiusPixels), s.hemisphereRays, pc.priming.seconds, double(pc.priming.rays),
      a.output.c_str());
  if (pc.priming.cancelled)
    throw Interrupted("interrupted; " + a.output +
                      " holds the records primed so far (the render path-traces where they miss)");
}

}  // namespace

void addCacheCommand(CLI::App& app) {
  CLI::App* cache = app.add_subcommand("cache", "Irradiance cache files (see `kiln cache build`)");
  cache->require_subcommand(1);
  const auto [cmd, args] = addCommand<CacheBuildArgs>(
      *cache, "build",
      "Prime an irradiance cache for a scene (the deterministic priming pass of --integrator ic) "
      "and write it to a .kic file for kiln render --cache.");
  addSceneOptions(cmd, args->scene, args->defines);
  addOutputOption(cmd, args->output, "Output cache file (.kic)");
  cmd->add_option("--spp", args->spp,
                  "The render's samples per pixel: sets the cache's schedule (default: the "
                  "scene's sample_count)")
      ->check(CLI::Range(1, 1 << 24));
  addSeedOption(cmd, args->seed);
  addThreadsOption(cmd, args->threads);
  addCacheOptions(cmd, args->cache, false);
  addQuietFlag(cmd, args->quiet);
  cmd->callback([args] { runCacheBuild(*args); });
}

}  // namespace kiln::cli

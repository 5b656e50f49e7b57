#include "pipeline/cache_options.h"

#include "render/core/error.h"

namespace kiln {

CacheSettings cacheSettingsFor(const CacheArgs& a, int spp) {
  CacheSettings s = a.base;
  s.radius = a.radius == "min" ? CacheSettings::Radius::Minimum : CacheSettings::Radius::Harmonic;
  if (s.minRadiusPixels > s.maxRadiusPixels)
    throw Error("--ic-min-radius (" + std::to_string(s.minRadiusPixels) +
                ") is larger than --ic-max-radius (" + std::to_string(s.maxRadiusPixels) + ")");
  return a.fixed ? s : scheduleFor(spp, s);
}

CacheFileInfo cacheInfoFor(const Scene& scene, const std::string& scenePath,
                           const std::map<std::string, std::string>& defines, int maxDepth, int spp,
                           uint64_t seed) {
  CacheFileInfo info;
  info.width = scene.width();
  info.height = scene.height();
  info.maxDepth = maxDepth;
  info.spp = spp;
  info.seed = seed;
  const std::vector<SourceFile> sources = sceneSources(scenePath, defines);
  info.sceneIdentity = sceneIdentity(sources, defines, info.width, info.height, maxDepth);
  info.sources = sourcesManifest(sources);
  return info;
}

PreparedCache prepareCache(const Scene& scene, IrradianceCacheIntegrator& ic, const CacheArgs& args,
                           const std::string& file, const CacheFileInfo& info, int threads,
                           bool progress, const std::atomic<bool>* cancel) {
  PreparedCache out;
  if (!file.empty()) {
    LoadedCache c = readCacheFile(file);
    checkCacheMatches(c.info, info, file);
    out.cache = std::move(c.cache);
    out.loaded = true;
  } else {
    const Bounds b = scene.bounds();
    out.cache = std::make_shared<IrradianceCache>(cacheSettingsFor(args, info.spp), b.lo, b.hi);
    PrimingOptions opt;
    opt.seed = info.seed;
    opt.threads = threads;
    opt.progress = progress;
    opt.cancel = cancel;
    out.priming = primeCache(scene, ic.path(), *out.cache, opt);
  }
  out.cache->freeze();
  ic.setCache(out.cache);
  ic.directSamples = args.directSamples;
  return out;
}

}  // namespace kiln

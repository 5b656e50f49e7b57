// The irradiance cache's settings, shared by `kiln render`, `kiln cache
// build` and `kiln bench cache`, and the one way they all get a cache:
// loaded from a .kic file or primed now.
#pragma once

#include <atomic>
#include <memory>
#include <string>

#include "cache/cache_file.h"
#include "cache/integrator_ic.h"
#include "cache/priming.h"

namespace kiln {

struct CacheArgs {
  CacheSettings base;  // for budgets up to kScheduleBase spp; scheduled above
  std::string radius = "harmonic";
  bool fixed = false;  // --ic-no-schedule: use the settings at every budget
  int directSamples = IrradianceCacheIntegrator::kDefaultDirectSamples;
};
// The settings for a render of `spp` samples per pixel (the schedule applied).
CacheSettings cacheSettingsFor(const CacheArgs& a, int spp);

// What identifies the scene a cache belongs to, for this run's options.
CacheFileInfo cacheInfoFor(const Scene& scene, const std::string& scenePath,
                           const std::map<std::string, std::string>& defines, int maxDepth, int spp,
                           uint64_t seed);

struct PreparedCache {
  std::shared_ptr<IrradianceCache> cache;
  PrimingStats priming;  // empty when loaded
  bool loaded = false;
};
// Gives `ic` its cache and settings: loads `file` (checked against `info`)
// when given, else primes a new cache with the scheduled settings.
PreparedCache prepareCache(const Scene& scene, IrradianceCacheIntegrator& ic, const CacheArgs& args,
                           const std::string& file, const CacheFileInfo& info, int threads,
                           bool progress, const std::atomic<bool>* cancel);

}  // namespace kiln

// The priming pass: places records before the render, over a fixed pixel
// pattern, so that where records go never depends on thread timing. Rounds
// run from a coarse grid (every 32nd pixel) to every pixel, each grid in four
// interleaved phases; within a phase every pattern pixel whose centre's
// lookup fails computes a record in parallel, and the phase's records join
// the cache in pixel order. The same scene, settings and seed give the same
// records, bitwise, on any number of threads.
#pragma once

#include <atomic>
#include <cstdint>

#include "cache/integrator_ic.h"
#include "cache/irradiance_cache.h"

namespace kiln {

struct PrimingOptions {
  uint64_t seed = 0;
  int threads = 0;  // 0: all cores
  bool progress = false;
  const std::atomic<bool>* cancel = nullptr;
};

struct PrimingStats {
  size_t records = 0;
  uint64_t rays = 0;
  double seconds = 0;
  bool cancelled = false;
};

// A new cache for `scene`, primed with `settings` (already scheduled).
PrimingStats primeCache(const Scene& scene, const PathIntegrator& path, IrradianceCache& cache,
                        const PrimingOptions& opt);

}  // namespace kiln

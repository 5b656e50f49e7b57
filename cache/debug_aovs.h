// The cache's debug AOVs, from a pass of 4 x 4 fixed sub-pixel rays per pixel
// after the render (so they do not depend on the render's samples):
//   ic.records   records whose point is visible in the pixel;
//   ic.weightSum the mean weight sum of lookups at first diffuse hits;
//   ic.fallback  the fraction of those lookups that failed (and path-trace).
#pragma once

#include <vector>

#include "cache/integrator_ic.h"

namespace kiln {

inline const std::vector<std::string> kCacheAovNames = {"ic.records", "ic.weightSum",
                                                        "ic.fallback"};

struct CacheAovs {
  int width = 0, height = 0;
  std::vector<float> data;  // interleaved, kCacheAovNames order
  double fallbackRate = 0;  // over every diffuse lookup of the pass
};

CacheAovs cacheDebugAovs(const Scene& scene, const IrradianceCacheIntegrator& ic, uint64_t seed,
                         int threads);

}  // namespace kiln

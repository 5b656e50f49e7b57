#include "cache/debug_aovs.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <utility>

#include "render/samplers/sampler.h"

namespace kiln {

namespace {

// Channels G and B: per pixel, the mean weight sum of the cache lookups at a
// 4 x 4 grid of first diffuse hits, and the fraction of them that failed.
// Returns the lookups and failures over the image.
std::pair<uint64_t, uint64_t> lookupAovs(const Scene& scene, const IrradianceCacheIntegrator& ic,
                                         uint64_t seed, int threads, CacheAovs& out) {
  const IrradianceCache* cache = ic.cache();
  const int w = scene.width(), h = scene.height();
  constexpr int kGrid = 4;
  std::vector<uint32_t> lookups(size_t(w) * h), failed(size_t(w) * h);
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(0, h, [&](int y) {
      IndependentSampler sampler(hashCombine(seed, 0xa0a5ULL), 1);
      for (int x = 0; x < w; ++x) {
        const size_t px = size_t(y) * w + x;
        float sum = 0;
        for (int s = 0; s < kGrid * kGrid; ++s) {
          sampler.startSample(uint32_t(px), uint64_t(s));
          const float fx = x + (s % kGrid + 0.5f) / kGrid, fy = y + (s / kGrid + 0.5f) / kGrid;
          const auto f =
              firstNonDeltaHit(scene, scene.camera().generateRay(fx, fy), sampler, ic.maxDepth);
          if (!f || !f->diffuse) continue;
          const CacheLookup lk = cache->lookup(f->hit.p, f->n);
          sum += lk.weightSum;
          ++lookups[px];
          failed[px] += lk.ok ? 0 : 1;
        }
        if (lookups[px] > 0) {
          out.data[px * 3 + 1] = sum / float(lookups[px]);
          out.data[px * 3 + 2] = float(failed[px]) / float(lookups[px]);
        }
      }
    });
  });
  uint64_t total = 0, fails = 0;
  for (size_t i = 0; i < lookups.size(); ++i) {
    total += lookups[i];
    fails += failed[i];
  }
  return {total, fails};
}

// Channel R: the records seen by the camera, projected, each counted where
// nothing is in front of it.
void recordAov(const Scene& scene, const IrradianceCache& cache, CacheAovs& out) {
  const int w = scene.width(), h = scene.height();
  for (const IrradianceRecord& r : cache.records()) {
    float fx, fy;
    if (!scene.camera().project(r.p, fx, fy)) continue;
    const int x = int(std::floor(fx)), y = int(std::floor(fy));
    if (x < 0 || y < 0 || x >= w || y >= h) continue;
    const Vec3 to = r.p - scene.camera().position();
    Ray ray;
    ray.o = scene.camera().position();
    ray.d = normalize(to);
    ray.tmax = length(to) * (1 - 1e-3f);
    Hit hit;
    if (scene.intersect(ray, hit)) continue;
    out.data[(size_t(y) * w + x) * 3] += 1;
  }
}

}  // namespace

CacheAovs cacheDebugAovs(const Scene& scene, const IrradianceCacheIntegrator& ic, uint64_t seed,
                         int threads) {
  CacheAovs out;
  out.width = scene.width();
  out.height = scene.height();
  out.data.assign(size_t(out.width) * out.height * 3, 0.0f);
  if (!ic.cache()) return out;
  const auto [total, fails] = lookupAovs(scene, ic, seed, threads, out);
  out.fallbackRate = total > 0 ? double(fails) / double(total) : 0;
  recordAov(scene, *ic.cache(), out);
  return out;
}

}  // namespace kiln

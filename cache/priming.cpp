#include "cache/priming.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <optional>
#include <vector>

#include "cache/record_sampling.h"
#include "render/core/progress.h"
#include "render/samplers/sampler.h"

namespace kiln {

namespace {
constexpr int kCoarsest = 32;
}

PrimingStats primeCache(const Scene& scene, const PathIntegrator& path, IrradianceCache& cache,
                        const PrimingOptions& opt) {
  const auto start = std::chrono::steady_clock::now();
  const int w = scene.width(), h = scene.height();
  const float pixelAngle = scene.camera().pixelAngle();
  PrimingStats stats;
  std::atomic<uint64_t> rays{0};
  Progress progress("priming cache", uint64_t(w) * h, opt.progress);
  tbb::task_arena arena(opt.threads > 0 ? opt.threads : tbb::task_arena::automatic);
  for (int spacing = kCoarsest; spacing >= 1; spacing /= 2) {
    for (int phase = 0; phase < 4; ++phase) {
      if (opt.cancel && opt.cancel->load()) {
        stats.cancelled = true;
        break;
      }
      // This phase's pixels: on the grid of `spacing`, offset by the phase
      // within the grid of 2 x spacing, and not on any coarser round's grid.
      std::vector<uint32_t> pixels;
      const int step = 2 * spacing;
      const int ox = (phase & 1) * spacing, oy = (phase >> 1) * spacing;
      for (int y = oy; y < h; y += step)
        for (int x = ox; x < w; x += step) {
          const bool coarser = spacing < kCoarsest && x % step == 0 && y % step == 0;
          if (!coarser) pixels.push_back(uint32_t(y) * w + x);
        }
      std::vector<std::optional<IrradianceRecord>> made(pixels.size());
      arena.execute([&] {
        tbb::parallel_for(size_t(0), pixels.size(), [&](size_t i) {
          const uint32_t px = pixels[i];
          IndependentSampler sampler(hashCombine(opt.seed, 0x9a1e7ULL), 1);
          sampler.startSample(px, 0);
          const Ray ray = scene.camera().generateRay(float(px % w) + 0.5f, float(px / w) + 0.5f);
          const auto f = firstNonDeltaHit(scene, ray, sampler, path.maxDepth);
          if (!f || !f->diffuse) return;
          if (cache.lookup(f->hit.p, f->n).ok) return;
          RecordRequest req;
          req.hit = &f->hit;
          req.n = f->n;
          req.depth = f->depth;
          req.pixelSize = f->travelled * pixelAngle;
          req.pixel = px;
          req.seed = opt.seed;
          uint64_t r = 0;
          made[i] = sampleRecord(scene, path, cache.settings(), req, r);
          rays += r;
        });
      });
      std::vector<IrradianceRecord> batch;
      for (auto& m : made)
        if (m) batch.push_back(*m);
      cache.add(batch);
      progress.advance(pixels.size());
    }
    if (stats.cancelled) break;
  }
  progress.finish();
  stats.records = cache.records().size();
  stats.rays = rays.load();
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return stats;
}

}  // namespace kiln
